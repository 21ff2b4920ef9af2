"""Sedov-Taylor point explosion, parametric similarity solution (docs/physics.md 5.2).

Sedov (1959) in the parametric form used by SWIFT's ``plotSolution.py`` and the paper
scripts (``sedov/analyticSolution.py``), for nu = 3 dimensions and adiabatic index g.
The similarity variable V runs over [2/((nu+2)g), 4/((nu+2)(g+1))] from the centre to
the shock.  Dimensionless profiles r~, rho~, v~, p~ are scaled with
F = (q t^nu rho0 / E0)^(-1/(nu+2)):  r = F t r~, v = F v~, P = F^2 rho0 p~, rho = rho0 rho~,
where q = int (rho~ v~^2/2 + p~/(g-1)) dV~ (V~ = 4 pi r~^3 / 3) is the energy integral.

Check values (gamma = 5/3, converged): q = 0.49359, r_s = 1.15167 (E0 t^2/rho0)^(1/5);
at t = 0.05: r_s = 0.34747, shock speed 2.7797, post-shock rho = 4, v = 2.0848,
P = 5.7952, central P = 1.7745.  The 1000-point "script" recipe gives q = 0.493598.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Recipe = Literal["converged", "script"]


@dataclass(frozen=True)
class SedovSimilarity:
    """Dimensionless profile from the centre (index 0) to the shock (last index)."""

    radius: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    energy_integral: float  #: q
    gamma: float
    nu: int


@dataclass(frozen=True)
class SedovSolution:
    """Dimensional Sedov profile at ``time`` (code units) plus the ambient state."""

    time: float
    radius: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    shock_radius: float
    shock_speed: float
    energy: float
    rho0: float
    p0: float
    gamma: float
    energy_integral: float

    def evaluate(self, r: np.ndarray, quantity: str = "pressure") -> np.ndarray:
        """Linear interpolation of ``quantity`` ('density', 'velocity', 'pressure') at radii r.

        For r >= r_s the ambient state (rho0, v = 0, P0) is returned.
        """
        r = np.asarray(r, dtype=float)
        table = getattr(self, quantity)
        ambient = {"density": self.rho0, "velocity": 0.0, "pressure": self.p0}[quantity]
        inside = np.interp(r, self.radius, table)
        return np.where(r < self.shock_radius, inside, ambient)


def _exponents(g: float, nu: int) -> tuple[float, float, float, float, float, float]:
    """Exponents a0..a5 of the parametric solution."""
    a0 = 2.0 / (nu + 2)
    a2 = (1.0 - g) / (2.0 * (g - 1.0) + nu)
    a3 = nu / (2.0 * (g - 1.0) + nu)
    a5 = 2.0 / (g - 2.0)
    a1 = ((nu + 2) * g / (2.0 + nu * (g - 1.0))) * (
        2.0 * nu * (2.0 - g) / (g * (nu + 2.0) ** 2) - a2
    )
    a4 = a1 * (nu + 2) / (2.0 - g)
    return a0, a1, a2, a3, a4, a5


def similarity_variable(
    g: float, nu: int, n_points: int, recipe: Recipe
) -> np.ndarray:
    """Samples of V from V_min (centre) to V_max (shock).

    ``script``: n_points uniform samples (the paper scripts, 1000 points).
    ``converged``: the uniform samples plus geometrically clustered ones towards V_min,
    where r~(V) has an integrable branch point; this converges q and the central
    pressure to better than 1e-6.
    """
    v_min = 2.0 / ((nu + 2) * g)
    v_max = 4.0 / ((nu + 2) * (g + 1))
    uniform = v_min + np.arange(n_points) * (v_max - v_min) / (n_points - 1.0)
    if recipe == "script":
        return uniform
    clustered = v_min + (v_max - v_min) * np.geomspace(1e-14, 1.0 / (n_points - 1), 400)
    return np.unique(np.concatenate([uniform, clustered]))


def similarity_profile(
    gamma: float = 5.0 / 3.0,
    nu: int = 3,
    n_points: int | None = None,
    recipe: Recipe = "converged",
) -> SedovSimilarity:
    """Dimensionless Sedov profile and its energy integral q (docs/physics.md 5.2).

    At V_min: r~ = rho~ = v~ = 0 and p~ = p~ of the next sample (the scripts' convention;
    in the converged recipe that next sample is within 1e-14 of V_min).
    ``n_points`` (uniform samples) defaults to 1000 for ``script`` and 4000 for ``converged``.
    """
    if n_points is None:
        n_points = 1000 if recipe == "script" else 4000
    g = gamma
    a0, a1, a2, a3, a4, a5 = _exponents(g, nu)
    v = similarity_variable(g, nu, n_points, recipe)
    d = (nu + 2) * (g + 1) - 2.0 * (2.0 + nu * (g - 1.0))
    beta0 = (nu + 2) * (g + 1) * v / 4.0
    beta1 = (nu + 2) * (g + 1) * g * v / (2.0 * (g - 1.0)) - (g + 1) / (g - 1.0)
    beta2 = -(nu + 2) * (g + 1) * (2.0 + nu * (g - 1.0)) * v / (2.0 * d) + (g + 1) * (nu + 2) / d
    beta3 = -(nu + 2) * (g + 1) * v / (2.0 * (g - 1.0)) + (g + 1) / (g - 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = beta0 ** (-a0) * beta1 ** (-a2) * beta2 ** (-a1)
        rho = ((g + 1) / (g - 1)) * beta1**a3 * beta3**a5 * beta2**a4
        p = (8.0 / ((g + 1) * (nu + 2) ** 2)) * beta0 ** (nu * a0) * beta3 ** (a5 + 1) * beta2 ** (
            a4 - 2 * a1
        )
        u = 4.0 * beta0 * r / ((g + 1) * (nu + 2))
    r[0] = rho[0] = u[0] = 0.0
    p[0] = p[1]
    volume = (math.pi ** (nu / 2.0) / math.gamma(nu / 2.0 + 1)) * r**nu
    energy_density = 0.5 * rho * u * u + p / (g - 1)
    q = float(0.5 * np.sum((energy_density[1:] + energy_density[:-1]) * np.diff(volume)))
    return SedovSimilarity(r, rho, u, p, q, g, nu)


def sedov_solution(
    time: float,
    energy: float = 1.0,
    rho0: float = 1.0,
    p0: float = 1.0e-6,
    gamma: float = 5.0 / 3.0,
    nu: int = 3,
    n_points: int | None = None,
    recipe: Recipe = "converged",
) -> SedovSolution:
    """Dimensional Sedov solution at ``time`` for blast energy ``energy`` (code units).

    Returns the profile inside the shock and r_s = F t; outside, the ambient (rho0, P0).
    The ambient pressure p0 is not included in the similarity solution (strong shock).
    """
    sim = similarity_profile(gamma, nu, n_points, recipe)
    factor = (sim.energy_integral * time**nu * rho0 / energy) ** (-1.0 / (nu + 2))
    shock_radius = factor * time
    return SedovSolution(
        time=time,
        radius=sim.radius * factor * time,
        density=sim.density * rho0,
        velocity=sim.velocity * factor,
        pressure=sim.pressure * factor**2 * rho0,
        shock_radius=shock_radius,
        shock_speed=2.0 / (nu + 2) * shock_radius / time,
        energy=energy,
        rho0=rho0,
        p0=p0,
        gamma=gamma,
        energy_integral=sim.energy_integral,
    )


def shock_radius_coefficient(gamma: float = 5.0 / 3.0, nu: int = 3) -> float:
    """xi_0 in r_s = xi_0 (E t^2 / rho0)^(1/(nu+2)); 1.15167 for gamma = 5/3, nu = 3."""
    q = similarity_profile(gamma, nu).energy_integral
    return q ** (-1.0 / (nu + 2))
