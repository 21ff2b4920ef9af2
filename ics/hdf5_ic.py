"""Reader and writer of initial-condition files in SWIFT's IC layout (docs/formats.md).

Units: code units (docs/physics.md 1.1). Coordinates and smoothing lengths are lengths,
velocities length/time, masses mass, internal energies energy per unit mass.
"""
from __future__ import annotations

import dataclasses
import os

import h5py
import numpy as np

from . import ICError
from toolbox.atomic import atomic_path


@dataclasses.dataclass
class ParticleSet:
    """Gas particles of one IC or glass file.

    Attributes:
        box: box side lengths, shape (3,).
        pos: positions, shape (N, 3), inside [0, box).
        vel: velocities, shape (N, 3).
        mass: masses, shape (N,).
        h: smoothing lengths (h, not the support H = gamma_K h), shape (N,).
        u: internal energy per unit mass, shape (N,).
        ids: particle IDs, shape (N,), uint64.
    """

    box: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    mass: np.ndarray
    h: np.ndarray
    u: np.ndarray
    ids: np.ndarray

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.pos.shape[0])

    def validate(self) -> None:
        """Raise ICError unless shapes, finiteness and positivity are sane."""
        n = self.n
        box = np.asarray(self.box, dtype=np.float64)
        if box.shape != (3,) or not np.all(np.isfinite(box)) or np.any(box <= 0):
            raise ICError(f"box must be 3 positive numbers, got {self.box!r}")
        checks = {"pos": (n, 3), "vel": (n, 3), "mass": (n,), "h": (n,), "u": (n,), "ids": (n,)}
        for name, shape in checks.items():
            arr = np.asarray(getattr(self, name))
            if arr.shape != shape:
                raise ICError(f"{name} has shape {arr.shape}, expected {shape}")
            if name != "ids" and not np.all(np.isfinite(arr)):
                raise ICError(f"{name} has non-finite values")
        if n == 0:
            raise ICError("no particles")
        if np.any(self.mass <= 0) or np.any(self.h <= 0) or np.any(self.u < 0):
            raise ICError("masses and smoothing lengths must be > 0 and energies >= 0")
        if np.any(self.pos < 0) or np.any(self.pos >= box):
            raise ICError("positions outside [0, box)")


def wrap_positions(pos: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Return positions wrapped periodically into [0, box) (guards x == box after rounding)."""
    box = np.asarray(box, dtype=np.float64)
    out = np.mod(pos, box)
    out[out >= box] = 0.0
    return out


def _write_datasets(group: h5py.Group, ps: ParticleSet) -> None:
    """Write the /PartType0 datasets of ``ps`` into ``group``."""
    group.create_dataset("Coordinates", data=np.asarray(ps.pos, dtype=np.float64))
    group.create_dataset("Velocities", data=np.asarray(ps.vel, dtype=np.float64))
    group.create_dataset("Masses", data=np.asarray(ps.mass, dtype=np.float64))
    group.create_dataset("SmoothingLength", data=np.asarray(ps.h, dtype=np.float64))
    group.create_dataset("InternalEnergy", data=np.asarray(ps.u, dtype=np.float64))
    group.create_dataset("ParticleIDs", data=np.asarray(ps.ids, dtype=np.uint64))


def write_ic(path: str | os.PathLike[str], ps: ParticleSet) -> None:
    """Write ``ps`` as a gas-only IC file at ``path`` (atomic: temp name, then rename)."""
    ps.validate()
    n = ps.n
    counts = np.zeros(6, dtype=np.uint32)
    high = np.zeros(6, dtype=np.uint32)
    counts[0] = n & 0xFFFFFFFF
    high[0] = n >> 32
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            header = f.create_group("Header")
            header.attrs["BoxSize"] = np.asarray(ps.box, dtype=np.float64)
            header.attrs["NumPart_Total"] = counts
            header.attrs["NumPart_Total_HighWord"] = high
            header.attrs["NumPart_ThisFile"] = counts
            header.attrs["MassTable"] = np.zeros(6, dtype=np.float64)
            header.attrs["Time"] = np.float64(0.0)
            header.attrs["Dimension"] = np.int32(3)
            header.attrs["Flag_Entropy_ICs"] = np.int32(0)
            header.attrs["NumFilesPerSnapshot"] = np.int32(1)
            _write_datasets(f.create_group("PartType0"), ps)


def _first(group: h5py.Group, names: tuple[str, ...], path: str) -> np.ndarray:
    """Read the first dataset of ``names`` present in ``group``."""
    for name in names:
        if name in group:
            return group[name][...]
    raise ICError(f"{path}: /PartType0 has none of {', '.join(names)}")


def read_particles(path: str | os.PathLike[str]) -> ParticleSet:
    """Read an IC file or an engine/SWIFT snapshot (either field spelling) into a ParticleSet.

    Missing velocities are read as zero; missing IDs as 1..N.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ICError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ICError(f"{path}: not an HDF5 file ({exc})") from None
    with f:
        if "Header" not in f or "PartType0" not in f:
            raise ICError(f"{path}: missing /Header or /PartType0")
        box = np.atleast_1d(np.asarray(f["Header"].attrs.get("BoxSize", np.nan), dtype=np.float64))
        if box.size == 1:
            box = np.repeat(box, 3)
        g = f["PartType0"]
        pos = np.asarray(_first(g, ("Coordinates",), path), dtype=np.float64)
        n = pos.shape[0]
        vel = (np.asarray(g["Velocities"][...], dtype=np.float64) if "Velocities" in g
               else np.zeros((n, 3)))
        mass = np.asarray(_first(g, ("Masses",), path), dtype=np.float64)
        h = np.asarray(_first(g, ("SmoothingLength", "SmoothingLengths"), path), dtype=np.float64)
        u = np.asarray(_first(g, ("InternalEnergy", "InternalEnergies"), path), dtype=np.float64)
        ids = (np.asarray(g["ParticleIDs"][...], dtype=np.uint64) if "ParticleIDs" in g
               else np.arange(1, n + 1, dtype=np.uint64))
    return ParticleSet(box=box, pos=pos, vel=vel, mass=mass, h=h, u=u, ids=ids)


def sequential_ids(n: int) -> np.ndarray:
    """Return particle IDs 1..n as uint64."""
    return np.arange(1, n + 1, dtype=np.uint64)


def read_unit_glass(path: str | os.PathLike[str], n_side: int) -> ParticleSet:
    """Read a glass that must hold n_side^3 particles in the periodic unit box.

    Positions are wrapped into [0, 1). Raises ICError on a count or box mismatch.
    """
    glass = read_particles(path)
    if glass.n != n_side**3:
        raise ICError(f"{os.fspath(path)}: {glass.n} particles, expected {n_side}^3 = {n_side**3}")
    if not np.allclose(glass.box, 1.0, rtol=0, atol=1e-12):
        raise ICError(f"{os.fspath(path)}: box {glass.box.tolist()}, expected the unit box")
    glass.box = np.ones(3)
    glass.pos = wrap_positions(glass.pos, glass.box)
    return glass
