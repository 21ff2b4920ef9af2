"""Gresho-Chan vortex: the stationary exact solution (docs/physics.md 5.3, paper eqs. 20-21).

R is the cylindrical radius from the vortex axis (x, y) = (1/2, 1/2); rho0 = 1 and no
background pressure is added (P0 = 0) unless asked for.  Pressure balances the
centrifugal term: dP/dR = rho0 v_phi^2 / R.
"""

from __future__ import annotations

import numpy as np

#: Pressure outside the vortex, 3 + 4 ln 2.
OUTER_PRESSURE = 3.0 + 4.0 * np.log(2.0)


def azimuthal_velocity(radius: np.ndarray) -> np.ndarray:
    """v_phi(R): 5R (R < 0.2), 2 - 5R (0.2 <= R < 0.4), 0 beyond (code units)."""
    r = np.asarray(radius, dtype=float)
    return np.where(r < 0.2, 5.0 * r, np.where(r < 0.4, 2.0 - 5.0 * r, 0.0))


def pressure(radius: np.ndarray, background: float = 0.0) -> np.ndarray:
    """P(R) + background: 5 + 12.5R^2; 9 + 12.5R^2 - 20R + 4 ln(5R); 3 + 4 ln 2."""
    r = np.asarray(radius, dtype=float)
    with np.errstate(divide="ignore"):
        middle = 9.0 + 12.5 * r * r - 20.0 * r + 4.0 * np.log(np.maximum(5.0 * r, 1e-300))
    inner = 5.0 + 12.5 * r * r
    return background + np.where(r < 0.2, inner, np.where(r < 0.4, middle, OUTER_PRESSURE))


def density(radius: np.ndarray, rho0: float = 1.0) -> np.ndarray:
    """Uniform density rho0."""
    return np.full_like(np.asarray(radius, dtype=float), rho0)
