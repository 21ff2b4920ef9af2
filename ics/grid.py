"""`ics grid`: the jittered cubic lattice a glass is relaxed from (docs/physics.md 5.1)."""
from __future__ import annotations

import numpy as np

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, sequential_ids, wrap_positions

#: Density (mass/length^3), pressure and initial h*N of the glass lattice (docs/physics.md 5.1).
GLASS_DENSITY = 2.0
GLASS_PRESSURE = 1.0
GLASS_H_TIMES_N = 1.2349


def make_grid(n_side: int, jitter: float = 1e-3, seed: int = 0) -> ParticleSet:
    """N^3 particles at the cell centres (i+1/2)/N of the periodic unit box.

    Each coordinate is displaced by a seeded uniform random amount in
    [-jitter, +jitter] * dx (dx = 1/N), so a run leaves the unstable lattice reproducibly.
    rho = 2 (m = 2/N^3), u = P/((gamma-1) rho) = 0.75 (P = 1), v = 0, h = 1.2349/N.
    """
    if n_side < 1:
        raise ICError(f"--n must be >= 1, got {n_side}")
    if not 0.0 <= jitter < 0.5:
        raise ICError(f"--jitter must be in [0, 0.5), got {jitter}")
    if seed < 0:
        raise ICError(f"--seed must be >= 0, got {seed}")
    dx = 1.0 / n_side
    centres = (np.arange(n_side, dtype=np.float64) + 0.5) * dx
    gx, gy, gz = np.meshgrid(centres, centres, centres, indexing="ij")
    pos = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    if jitter > 0.0:
        rng = np.random.default_rng(seed)
        pos += rng.uniform(-jitter * dx, jitter * dx, size=pos.shape)
    box = np.ones(3)
    n = n_side**3
    u = GLASS_PRESSURE / ((GAMMA - 1.0) * GLASS_DENSITY)
    return ParticleSet(
        box=box,
        pos=wrap_positions(pos, box),
        vel=np.zeros((n, 3)),
        mass=np.full(n, GLASS_DENSITY / n),
        h=np.full(n, GLASS_H_TIMES_N / n_side),
        u=np.full(n, u),
        ids=sequential_ids(n),
    )
