"""`ics noh`: the 3D spherical Noh implosion (Noh 1987), an open (non-periodic) box.

Cold gas (rho0 = 1, P0 = 1e-6) inside a sphere of radius 1 falls radially inward at speed 1.
An infinitely strong shock leaves the centre at speed 1/3; behind it the gas is at rest with
rho = 64 for gamma = 5/3 (analysis/exact/noh.py). The sphere sits at the centre of a box of side 4
so that nothing reaches a box face; by t_end = 0.6 the shock is at r = 0.2 and the outer edge at 0.4.
"""
from __future__ import annotations

import numpy as np

from . import GAMMA, DEFAULT_ETA
from .hdf5_ic import ParticleSet, sequential_ids
from .lattice import sphere_lattice

RHO0 = 1.0
P0 = 1e-6
SPEED = 1.0
RADIUS = 1.0
BOX_SIDE = 4.0
T_END = 0.6
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = (0.2, 0.4)
STATS_DT = 1e-2


def make_noh(n_across: int, jitter: float = 0.0, seed: int = 0) -> ParticleSet:
    """Noh IC: lattice sphere (n_across cells over the diameter), m = rho0 dx^3, v = -SPEED r_hat."""
    centre = np.full(3, 0.5 * BOX_SIDE)
    pos, dx = sphere_lattice(n_across, RADIUS, centre, jitter, seed)
    offset = pos - centre
    r = np.linalg.norm(offset, axis=1)
    vel = -SPEED * offset / r[:, None]  # the lattice has no point at r = 0 (cell centres)
    n = pos.shape[0]
    return ParticleSet(box=np.full(3, BOX_SIDE), pos=pos, vel=vel, mass=np.full(n, RHO0 * dx**3),
                       h=np.full(n, DEFAULT_ETA * dx), u=np.full(n, P0 / ((GAMMA - 1.0) * RHO0)),
                       ids=sequential_ids(n))
