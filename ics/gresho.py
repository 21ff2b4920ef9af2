"""`ics gresho`: Gresho-Chan vortex in the periodic unit box (docs/physics.md 5.3)."""
from __future__ import annotations

import math

import numpy as np

from . import GAMMA
from .hdf5_ic import ParticleSet, read_unit_glass, sequential_ids

RHO0 = 1.0
T_END = 1.0
DT_MIN = 1e-9
DT_MAX = 1e-2
OUTPUT_LIST = tuple(round(0.1 * k, 10) for k in range(1, 11))
STATS_DT = 1e-2


def v_phi(radius: np.ndarray) -> np.ndarray:
    """Azimuthal velocity v_phi(R) of the vortex (velocity units)."""
    r = np.asarray(radius, dtype=np.float64)
    return np.where(r < 0.2, 5.0 * r, np.where(r < 0.4, 2.0 - 5.0 * r, 0.0))


def pressure(radius: np.ndarray) -> np.ndarray:
    """Pressure P(R) of the vortex with no background pressure (P0 = 0)."""
    r = np.asarray(radius, dtype=np.float64)
    safe = np.maximum(r, 1e-300)
    inner = 5.0 + 12.5 * r**2
    middle = 9.0 + 12.5 * r**2 - 20.0 * r + 4.0 * np.log(5.0 * safe)
    outer = 3.0 + 4.0 * math.log(2.0)
    return np.where(r < 0.2, inner, np.where(r < 0.4, middle, outer))


def make_gresho(glass_path: str, n_side: int) -> ParticleSet:
    """Gresho IC from an N^3 glass: rho0 = 1 (m = 1/N^3), v = v_phi(R) e_phi around the z
    axis through (1/2, 1/2), u = P(R)/((gamma-1) rho0), h = glass h."""
    glass = read_unit_glass(glass_path, n_side)
    n = glass.n
    dx = glass.pos[:, 0] - 0.5
    dy = glass.pos[:, 1] - 0.5
    radius = np.hypot(dx, dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        factor = np.where(radius > 0, v_phi(radius) / radius, 0.0)
    vel = np.stack([-dy * factor, dx * factor, np.zeros(n)], axis=1)
    u = pressure(radius) / ((GAMMA - 1.0) * RHO0)
    return ParticleSet(box=glass.box, pos=glass.pos, vel=vel, mass=np.full(n, RHO0 / n),
                       h=glass.h.copy(), u=u, ids=sequential_ids(n))
