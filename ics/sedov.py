"""`ics sedov`: Sedov-Taylor blast in the periodic unit box (docs/physics.md 5.2)."""
from __future__ import annotations

import numpy as np

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, read_unit_glass, sequential_ids

RHO0 = 1.0
P0 = 1e-6
E0 = 1.0
N_HOT = 15
H_FACTOR = 0.3
T_END = 0.05
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = (0.01, 0.02, 0.03, 0.04)
STATS_DT = 1e-3
CENTRE = np.array([0.5, 0.5, 0.5])


def make_sedov(glass_path: str, n_side: int, energy: float = E0, p0: float = P0) -> ParticleSet:
    """Sedov IC from an N^3 glass: rho0 = 1 (m = 1/N^3), u0 = P0/((gamma-1) rho0) with
    P0 = 1e-6, v = 0, h = 0.3 h_glass; the 15 particles nearest (1/2, 1/2, 1/2) get
    u = E0/(15 m) (E0 = 1), i.e. thermal energy E0/15 each (replacing the background).
    ``energy`` and ``p0`` replace E0 and P0 (the stress suite's hard Sedov)."""
    if energy <= 0 or p0 <= 0:
        raise ICError(f"need --energy > 0 and --p0 > 0, got {energy}, {p0}")
    glass = read_unit_glass(glass_path, n_side)
    n = glass.n
    mass = np.full(n, RHO0 / n)
    u = np.full(n, p0 / ((GAMMA - 1.0) * RHO0))
    dist = np.linalg.norm(glass.pos - CENTRE, axis=1)
    hot = np.argsort(dist, kind="stable")[: min(N_HOT, n)]
    u[hot] = energy / (hot.size * mass[hot])
    return ParticleSet(box=glass.box, pos=glass.pos, vel=np.zeros((n, 3)), mass=mass,
                       h=H_FACTOR * glass.h, u=u, ids=sequential_ids(n))
