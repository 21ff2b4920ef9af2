"""Noh (1987) implosion: cold gas falling radially inward at speed v0 onto the centre.

In nu dimensions an infinitely strong shock leaves the centre at speed S = (gamma - 1) v0 / 2.
Behind it (r < S t) the gas is at rest with
    rho2 = rho0 ((gamma + 1)/(gamma - 1))^nu,   e2 = v0^2 / 2,   P2 = (gamma - 1) rho2 e2;
ahead of it the cold gas is compressed by the convergence alone:
    rho1(r, t) = rho0 (1 + v0 t / r)^(nu - 1),  v = -v0,  P = 0.
For gamma = 5/3, nu = 3: rho2 = 64 rho0, S = v0 / 3, P2 = 64/3 rho0 v0^2, and just ahead of the
shock rho1 = 16 rho0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class NohSolution:
    time: float
    gamma: float = 5.0 / 3.0
    rho0: float = 1.0
    speed: float = 1.0
    nu: int = 3

    @property
    def shock_speed(self) -> float:
        return 0.5 * (self.gamma - 1.0) * self.speed

    @property
    def shock_radius(self) -> float:
        return self.shock_speed * self.time

    @property
    def post_density(self) -> float:
        return self.rho0 * ((self.gamma + 1.0) / (self.gamma - 1.0)) ** self.nu

    @property
    def post_pressure(self) -> float:
        return (self.gamma - 1.0) * self.post_density * 0.5 * self.speed**2

    def pre_density(self, r: np.ndarray) -> np.ndarray:
        r = np.asarray(r, dtype=float)
        return self.rho0 * (1.0 + self.speed * self.time / r) ** (self.nu - 1)

    def evaluate(self, r: np.ndarray, quantity: str = "density") -> np.ndarray:
        """'density', 'velocity' (radial) or 'pressure' at radii r > 0."""
        r = np.asarray(r, dtype=float)
        inside = r < self.shock_radius
        if quantity == "density":
            with np.errstate(divide="ignore"):
                return np.where(inside, self.post_density, self.pre_density(np.maximum(r, 1e-300)))
        if quantity == "velocity":
            return np.where(inside, 0.0, -self.speed)
        if quantity == "pressure":
            return np.where(inside, self.post_pressure, 0.0)
        raise ValueError(f"unknown Noh quantity {quantity!r}")
