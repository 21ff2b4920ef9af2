"""`ics kh`: a supersonic Kelvin-Helmholtz shear layer in a periodic slab.

Box 1 x 1 x (layers dx); rho = 1, P = 1 everywhere (c_s = sqrt(gamma)); the band 1/4 < y < 3/4
moves at +dv/2 in x, the rest at -dv/2, with dv = mach c_s (the Mach number of the shear, the
velocity jump over the sound speed), so the total momentum is zero. A seed mode
v_y = amplitude dv sin(4 pi x) on both interfaces (Gaussian of width 0.05) starts the instability.
No exact solution: the checks are health and conservation.
"""
from __future__ import annotations

import math

import numpy as np

from . import GAMMA, DEFAULT_ETA, ICError
from .hdf5_ic import ParticleSet, sequential_ids, wrap_positions
from .lattice import box_lattice

RHO0 = 1.0
P0 = 1.0
SEED_WIDTH = 0.05
T_END = 1.0
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = (0.25, 0.5, 0.75)
STATS_DT = 1e-2


def sound_speed() -> float:
    return math.sqrt(GAMMA * P0 / RHO0)


def make_kh(n: int, layers: int, mach: float, amplitude: float = 0.05, jitter: float = 0.0,
            seed: int = 0) -> ParticleSet:
    """n x n x layers lattice (dx = 1/n); shear dv = mach c_s; seed amplitude in units of dv."""
    if layers < 2 or mach <= 0:
        raise ICError(f"need --layers >= 2 and --mach > 0, got {layers}, {mach}")
    dx = 1.0 / n
    box = np.array([1.0, 1.0, layers * dx])
    pos = wrap_positions(box_lattice((n, n, layers), dx, jitter, seed), box)
    count = pos.shape[0]
    dv = mach * sound_speed()
    x, y = pos[:, 0], pos[:, 1]
    band = (y > 0.25) & (y < 0.75)
    vel = np.zeros((count, 3))
    vel[:, 0] = np.where(band, 0.5 * dv, -0.5 * dv)
    envelope = (np.exp(-((y - 0.25) ** 2) / (2 * SEED_WIDTH**2))
                + np.exp(-((y - 0.75) ** 2) / (2 * SEED_WIDTH**2)))
    vel[:, 1] = amplitude * dv * np.sin(4.0 * math.pi * x) * envelope
    return ParticleSet(box=box, pos=pos, vel=vel, mass=np.full(count, RHO0 * dx**3),
                       h=np.full(count, DEFAULT_ETA * dx),
                       u=np.full(count, P0 / ((GAMMA - 1.0) * RHO0)), ids=sequential_ids(count))
