"""`ics evrard`: Evrard collapse of a cold gas sphere, isolated, self-gravitating (docs/physics.md 5.4)."""
from __future__ import annotations

import math

import numpy as np

from . import ICError
from .hdf5_ic import ParticleSet, sequential_ids

TOTAL_MASS = 1.0
RADIUS = 1.0
U0 = 0.05
BOX_SIDE = 100.0
CENTRE = np.array([50.0, 50.0, 50.0])
DEFAULT_SEED = 20190505
T_END = 0.8
DT_MIN = 1e-7
DT_MAX = 1e-3
H_MAX = 0.5
SOFTENING = 0.001
OUTPUT_LIST = (0.2, 0.4, 0.6)
STATS_DT = 1e-2


def make_evrard(n_side: int, seed: int = DEFAULT_SEED) -> ParticleSet:
    """Evrard IC: N = n^3 particles drawn with rho(r) = M/(2 pi R^2 r) (M(<r) = M (r/R)^2):
    r = R sqrt(U1), cos(theta) = 2 U2 - 1, phi = 2 pi U3, around (50, 50, 50) in a box of
    side 100; m = M/N, u = 0.05, v = 0, h = 2 R / N^(1/3). numpy's PCG64 with ``seed``."""
    if n_side < 1:
        raise ICError(f"--n must be >= 1, got {n_side}")
    if seed < 0:
        raise ICError(f"--seed must be >= 0, got {seed}")
    n = n_side**3
    rng = np.random.default_rng(seed)
    draws = rng.random((n, 3))
    r = RADIUS * np.sqrt(draws[:, 0])
    cos_t = 2.0 * draws[:, 1] - 1.0
    sin_t = np.sqrt(np.clip(1.0 - cos_t**2, 0.0, None))
    phi = 2.0 * math.pi * draws[:, 2]
    offset = np.stack([r * sin_t * np.cos(phi), r * sin_t * np.sin(phi), r * cos_t], axis=1)
    return ParticleSet(box=np.full(3, BOX_SIDE), pos=CENTRE + offset, vel=np.zeros((n, 3)),
                       mass=np.full(n, TOTAL_MASS / n), h=np.full(n, 2.0 * RADIUS / n_side),
                       u=np.full(n, U0), ids=sequential_ids(n))
