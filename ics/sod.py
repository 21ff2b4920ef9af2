"""`ics sod`: Sod shock tube in a periodic 2 x 0.5 x 0.5 box (docs/physics.md 5.5)."""
from __future__ import annotations

import numpy as np

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, read_unit_glass, sequential_ids, wrap_positions

RHO_L, P_L = 1.0, 1.0
RHO_R, P_R = 0.125, 0.1
BOX = np.array([2.0, 0.5, 0.5])
SCALE = 0.5
T_END = 0.2
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = (0.05, 0.1, 0.15)
STATS_DT = 1e-3


def _two_copies(glass: ParticleSet, x0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, h and velocities of two half-scaled copies of ``glass`` at x0 and x0 + 0.5."""
    pos = SCALE * glass.pos
    shifted = [pos + np.array([x0 + SCALE * k, 0.0, 0.0]) for k in (0, 1)]
    return (np.concatenate(shifted), np.concatenate([SCALE * glass.h] * 2),
            np.concatenate([SCALE * glass.vel] * 2))


def make_sod(glass_high_path: str, glass_low_path: str, n_side: int,
             zero_velocities: bool = False, p_left: float = P_L, p_right: float = P_R) -> ParticleSet:
    """Sod IC for resolution label N: left (x in [0,1]) two copies of the (2N)^3 glass,
    right (x in [1,2]) two copies of the N^3 glass, coordinates and h scaled by 1/2.

    Left rho = 1, P = 1; right rho = 1/8, P = 0.1; m = rho * 0.25 / (count on that side)
    (equal on both sides); u = P/((gamma-1) rho); velocities = glass velocities / 2, or 0
    with ``zero_velocities``. ``p_left`` / ``p_right`` replace the pressures (the densities are
    fixed by the glasses' particle counts): the stress suite's 10^5 pressure-ratio tube.
    """
    if p_left <= 0 or p_right <= 0:
        raise ICError(f"need --p-left > 0 and --p-right > 0, got {p_left}, {p_right}")
    high = read_unit_glass(glass_high_path, 2 * n_side)
    low = read_unit_glass(glass_low_path, n_side)
    pos_l, h_l, v_l = _two_copies(high, 0.0)
    pos_r, h_r, v_r = _two_copies(low, 1.0)
    n_l, n_r = pos_l.shape[0], pos_r.shape[0]
    side_volume = 1.0 * BOX[1] * BOX[2]
    mass = np.concatenate([np.full(n_l, RHO_L * side_volume / n_l),
                           np.full(n_r, RHO_R * side_volume / n_r)])
    u = np.concatenate([np.full(n_l, p_left / ((GAMMA - 1.0) * RHO_L)),
                        np.full(n_r, p_right / ((GAMMA - 1.0) * RHO_R))])
    vel = np.concatenate([v_l, v_r])
    if zero_velocities:
        vel[:] = 0.0
    n = n_l + n_r
    return ParticleSet(box=BOX.copy(), pos=wrap_positions(np.concatenate([pos_l, pos_r]), BOX),
                       vel=vel, mass=mass, h=np.concatenate([h_l, h_r]), u=u,
                       ids=sequential_ids(n))
