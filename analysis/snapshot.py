"""The one snapshot and run-summary loader used by every analysis module.

Snapshots follow SWIFT's layout (docs/formats.md): ``/Header`` attributes ``BoxSize``
and ``Time``; ``/PartType0`` datasets ``Coordinates``, ``Velocities``, ``Masses``,
``Densities``, ``Pressures``, ``InternalEnergies``, ``SmoothingLengths``,
``ParticleIDs``; ``/HydroScheme`` attributes ``Scheme`` and ``Kernel function``.
IC-style names (``InternalEnergy``, ``SmoothingLength``) are accepted too, so an
initial-condition file can be loaded the same way.  All values are code units.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

import h5py
import numpy as np

GAMMA = 5.0 / 3.0

_ALIASES: dict[str, tuple[str, ...]] = {
    "coordinates": ("Coordinates",),
    "velocities": ("Velocities",),
    "masses": ("Masses",),
    "densities": ("Densities", "Density"),
    "pressures": ("Pressures", "Pressure"),
    "internal_energies": ("InternalEnergies", "InternalEnergy"),
    "smoothing_lengths": ("SmoothingLengths", "SmoothingLength"),
    "particle_ids": ("ParticleIDs",),
}


def _decode(value: Any) -> Any:
    """HDF5 attribute -> plain python (bytes to str, 1-element arrays to scalars)."""
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "SO":
            items = [_decode(v) for v in value.ravel()]
            return items[0] if len(items) == 1 else items
        if value.size == 1:
            return value.ravel()[0].item()
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass(frozen=True)
class Snapshot:
    """Gas particles of one snapshot (arrays of length N; vectors N x 3)."""

    path: str
    time: float
    box_size: np.ndarray  #: (3,)
    coordinates: np.ndarray
    velocities: np.ndarray
    masses: np.ndarray
    densities: np.ndarray
    pressures: np.ndarray
    internal_energies: np.ndarray
    smoothing_lengths: np.ndarray
    particle_ids: np.ndarray
    scheme: str | None = None
    kernel: str | None = None
    hydro_scheme: dict[str, Any] = field(default_factory=dict)
    header: dict[str, Any] = field(default_factory=dict)

    @property
    def n_particles(self) -> int:
        """Number of gas particles."""
        return int(self.coordinates.shape[0])

    @property
    def centre(self) -> np.ndarray:
        """Box centre (3,)."""
        return 0.5 * self.box_size

    def offsets(self) -> np.ndarray:
        """Positions relative to the box centre (N, 3)."""
        return self.coordinates - self.centre

    def spherical_radius(self) -> np.ndarray:
        """3D distance from the box centre."""
        return np.sqrt(np.sum(self.offsets() ** 2, axis=1))

    def cylindrical_radius(self) -> np.ndarray:
        """Distance from the axis through the box centre parallel to z."""
        d = self.offsets()
        return np.hypot(d[:, 0], d[:, 1])


def _read_dataset(group: h5py.Group, key: str, required: bool) -> np.ndarray | None:
    for name in _ALIASES[key]:
        if name in group:
            return np.asarray(group[name][...])
    if required:
        raise KeyError(f"/PartType0 has none of {_ALIASES[key]}")
    return None


def load_snapshot(path: str | os.PathLike[str]) -> Snapshot:
    """Read a snapshot (or an IC file) into a :class:`Snapshot`.

    Missing ``Pressures`` are computed as (gamma - 1) rho u (gamma = 5/3); missing
    ``Densities`` or ``Pressures`` in an IC file become NaN.  Scheme and kernel come
    from ``/HydroScheme`` attributes ``Scheme name`` (this engine; else SWIFT's ``Scheme``) and ``Kernel function`` (None if absent).
    """
    with h5py.File(path, "r") as f:
        header = {k: _decode(v) for k, v in f["/Header"].attrs.items()} if "Header" in f else {}
        gas = f["/PartType0"]
        coords = _read_dataset(gas, "coordinates", True).astype(float)
        n = coords.shape[0]
        nan = np.full(n, np.nan)
        velocities = _read_dataset(gas, "velocities", False)
        masses = _read_dataset(gas, "masses", True).astype(float)
        densities = _read_dataset(gas, "densities", False)
        u = _read_dataset(gas, "internal_energies", False)
        pressures = _read_dataset(gas, "pressures", False)
        h = _read_dataset(gas, "smoothing_lengths", False)
        ids = _read_dataset(gas, "particle_ids", False)
        hydro = (
            {k: _decode(v) for k, v in f["/HydroScheme"].attrs.items()}
            if "HydroScheme" in f
            else {}
        )
    densities = nan if densities is None else densities.astype(float)
    u = nan if u is None else u.astype(float)
    if pressures is None:
        pressures = (GAMMA - 1.0) * densities * u
    box = np.atleast_1d(np.asarray(header.get("BoxSize", [1.0, 1.0, 1.0]), dtype=float))
    if box.size == 1:
        box = np.repeat(box, 3)
    return Snapshot(
        path=str(path),
        time=float(np.ravel(header.get("Time", 0.0))[0]),  # SWIFT stores it as a length-1 array
        box_size=box,
        coordinates=coords,
        velocities=np.zeros_like(coords) if velocities is None else velocities.astype(float),
        masses=masses,
        densities=densities,
        pressures=np.asarray(pressures, dtype=float),
        internal_energies=u,
        smoothing_lengths=nan if h is None else h.astype(float),
        particle_ids=np.arange(1, n + 1, dtype=np.uint64) if ids is None else ids,
        scheme=_as_str(hydro.get("Scheme name", hydro.get("Scheme"))),
        kernel=_as_str(hydro.get("Kernel function")),
        hydro_scheme=hydro,
        header=header,
    )


def _as_str(value: Any) -> str | None:
    if value is None:
        return None
    return str(value).strip()


def load_run_summary(path: str | os.PathLike[str] | None) -> dict[str, Any]:
    """Read ``run_summary.json`` (docs/formats.md); an absent path gives {}."""
    if path is None:
        return {}
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)


def write_snapshot(
    path: str | os.PathLike[str],
    *,
    coordinates: np.ndarray,
    velocities: np.ndarray,
    masses: np.ndarray,
    densities: np.ndarray,
    pressures: np.ndarray,
    internal_energies: np.ndarray | None = None,
    smoothing_lengths: np.ndarray | None = None,
    box_size: tuple[float, float, float] | np.ndarray = (1.0, 1.0, 1.0),
    time: float = 0.0,
    scheme: str = "pu",
    kernel: str = "wendland-c2",
) -> None:
    """Write a minimal snapshot in the engine's layout (used by tests and tools).

    The file is written under a temporary name and renamed.
    """
    from toolbox.atomic import atomic_path

    n = len(masses)
    if internal_energies is None:
        internal_energies = pressures / ((GAMMA - 1.0) * densities)
    if smoothing_lengths is None:
        smoothing_lengths = np.full(n, 0.1)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            hdr = f.create_group("Header")
            hdr.attrs["BoxSize"] = np.asarray(box_size, dtype=float)
            hdr.attrs["Time"] = float(time)
            hdr.attrs["NumPart_Total"] = np.array([n, 0, 0, 0, 0, 0], dtype=np.uint32)
            hdr.attrs["NumPart_ThisFile"] = np.array([n, 0, 0, 0, 0, 0], dtype=np.uint32)
            hdr.attrs["Dimension"] = 3
            hdr.attrs["Scale-factor"] = 1.0
            hdr.attrs["Redshift"] = 0.0
            gas = f.create_group("PartType0")
            gas["Coordinates"] = np.asarray(coordinates, dtype=float)
            gas["Velocities"] = np.asarray(velocities, dtype=float)
            gas["Masses"] = np.asarray(masses, dtype=float)
            gas["Densities"] = np.asarray(densities, dtype=float)
            gas["Pressures"] = np.asarray(pressures, dtype=float)
            gas["InternalEnergies"] = np.asarray(internal_energies, dtype=float)
            gas["SmoothingLengths"] = np.asarray(smoothing_lengths, dtype=float)
            gas["ParticleIDs"] = np.arange(1, n + 1, dtype=np.uint64)
            hs = f.create_group("HydroScheme")
            hs.attrs["Scheme"] = np.bytes_(scheme)
            hs.attrs["Kernel function"] = np.bytes_(kernel)
            hs.attrs["Resolution parameter"] = 1.2348
