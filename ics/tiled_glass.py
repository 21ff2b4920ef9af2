"""`ics glass-tile`: a (kM)^3 glass from k^3 copies of a relaxed periodic M^3 glass.

SWIFT's example initial conditions replicate small periodic glasses instead of relaxing a large
lattice (a faithful t = 100 relaxation, docs/physics.md 5.1, costs ~N^4: N^3 particles times ~N
steps). A periodic glass tiles the box without seams: copy (i, j, l) of the M^3 glass goes to
(pos + (i, j, l) box) / k, for i, j, l in 0..k-1, so the tiled set fills the same box at k^3 times the
number density. Masses shrink by k^3 (the density is unchanged), smoothing lengths by k (the same
neighbour number), internal energies and velocities are kept (the residual motion keeps its Mach
number). The copy is exactly periodic with period box/k; a short damped relaxation afterwards
(`ics glass-params --grid <tiled> --mode fast ...`, pipelines/glass.smk) lets the particles
decorrelate across tiles.
"""
from __future__ import annotations

import numpy as np

from . import ICError
from .hdf5_ic import ParticleSet, read_particles, sequential_ids, wrap_positions


def tile_glass(glass: ParticleSet, copies: int) -> ParticleSet:
    """``copies``^3 copies of the periodic ``glass`` in its own box (see the module doc)."""
    if copies < 1:
        raise ICError(f"--copies must be >= 1, got {copies}")
    k = int(copies)
    box = np.asarray(glass.box, dtype=np.float64)
    base = wrap_positions(glass.pos, box)
    # Copy order: x fastest, then y, then z; each copy keeps the base glass's particle order.
    offsets = np.array([(i, j, l) for l in range(k) for j in range(k) for i in range(k)],
                       dtype=np.float64)
    pos = ((base[None, :, :] + offsets[:, None, :] * box) / k).reshape(-1, 3)
    reps = k**3
    return ParticleSet(box=box.copy(), pos=wrap_positions(pos, box),
                       vel=np.tile(glass.vel, (reps, 1)),
                       mass=np.tile(glass.mass / reps, reps),
                       h=np.tile(glass.h / k, reps),
                       u=np.tile(glass.u, reps),
                       ids=sequential_ids(glass.n * reps))


def tile_glass_file(glass_path: str, copies: int, n_side: int | None = None) -> ParticleSet:
    """The tiled glass of the file ``glass_path``; ``n_side`` (if given) must be M * copies."""
    glass = read_particles(glass_path)
    m_side = round(glass.n ** (1.0 / 3.0))
    if m_side**3 != glass.n:
        raise ICError(f"{glass_path}: {glass.n} particles is not a cube M^3")
    if n_side is not None and m_side * copies != n_side:
        raise ICError(f"{glass_path}: {m_side}^3 glass x {copies}^3 copies is "
                      f"{m_side * copies}^3, not the requested --n {n_side}")
    return tile_glass(glass, copies)
