"""`ics noisy-glass`: a uniform gas at rest on a glass whose positions carry random noise.

rho = 1 (m = 1/N^3), P = 1 (u = 1.5), v = 0, h from the glass. Each coordinate is displaced by a
seeded uniform amount in [-noise dx, +noise dx] (dx = 1/N; noise 0.1 = "10 % noise"), so the
rms displacement per axis is noise dx / sqrt(3). The exact answer is
that the gas stays uniform and at rest: the noise only seeds pressure fluctuations that decay.
"""
from __future__ import annotations

import numpy as np

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, read_unit_glass, sequential_ids, wrap_positions

RHO0 = 1.0
P0 = 1.0
T_END = 1.0
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = (0.25, 0.5)
STATS_DT = 1e-2


def make_noisy_glass(glass_path: str, n_side: int, noise: float, seed: int = 0) -> ParticleSet:
    if not 0.0 <= noise < 0.5:
        raise ICError(f"--noise must be in [0, 0.5), got {noise}")
    glass = read_unit_glass(glass_path, n_side)
    dx = 1.0 / n_side
    rng = np.random.default_rng(seed)
    pos = wrap_positions(glass.pos + rng.uniform(-noise * dx, noise * dx, glass.pos.shape), glass.box)
    n = glass.n
    return ParticleSet(box=glass.box, pos=pos, vel=np.zeros((n, 3)), mass=np.full(n, RHO0 / n),
                       h=glass.h.copy(), u=np.full(n, P0 / ((GAMMA - 1.0) * RHO0)),
                       ids=sequential_ids(n))
