"""`ics blast2`: two interacting blast waves (Woodward & Colella 1984) in a periodic tube.

The original has reflecting walls at x = 0 and 1. A periodic tube of length 2 holding the state
and its mirror image (x -> 2 - x) has the same solution on [0, 1]: x = 0 and x = 1 are symmetry
planes, so no wall boundary condition is needed. rho = 1, v = 0; P = 1000 (x < 0.1), 0.01, 100
(x > 0.9). t_end 0.038, the classic end time, after the two blasts have collided.
"""
from __future__ import annotations

import numpy as np

from . import GAMMA, DEFAULT_ETA, ICError
from .hdf5_ic import ParticleSet, sequential_ids, wrap_positions
from .lattice import box_lattice

RHO0 = 1.0
P_LEFT, P_MIDDLE, P_RIGHT = 1000.0, 0.01, 100.0
X_LEFT, X_RIGHT = 0.1, 0.9
T_END = 0.038
DT_MIN = 1e-10
DT_MAX = 1e-3
OUTPUT_LIST = (0.01, 0.028)
STATS_DT = 1e-3


def pressure(x: np.ndarray) -> np.ndarray:
    """Initial pressure on the mirrored tube [0, 2)."""
    xm = np.where(x < 1.0, x, 2.0 - x)
    return np.where(xm < X_LEFT, P_LEFT, np.where(xm > X_RIGHT, P_RIGHT, P_MIDDLE))


def make_blast2(n_per_unit: int, n_cross: int, jitter: float = 0.0, seed: int = 0) -> ParticleSet:
    """Lattice of spacing 1/n_per_unit in a box 2 x (n_cross dx) x (n_cross dx)."""
    if n_cross < 2:
        raise ICError(f"--n-cross must be >= 2, got {n_cross}")
    dx = 1.0 / n_per_unit
    box = np.array([2.0, n_cross * dx, n_cross * dx])
    pos = wrap_positions(box_lattice((2 * n_per_unit, n_cross, n_cross), dx, jitter, seed), box)
    n = pos.shape[0]
    return ParticleSet(box=box, pos=pos, vel=np.zeros((n, 3)), mass=np.full(n, RHO0 * dx**3),
                       h=np.full(n, DEFAULT_ETA * dx), u=pressure(pos[:, 0]) / ((GAMMA - 1.0) * RHO0),
                       ids=sequential_ids(n))
