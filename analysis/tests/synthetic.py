"""Synthetic snapshots built from the exact solutions (formats.md layout), for the tests.

Each builder returns the keyword arguments of :func:`analysis.snapshot.write_snapshot`;
``perturbation`` multiplies the scored quantity by (1 + perturbation * noise) with a
seeded standard normal noise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from analysis.exact import gresho
from analysis.exact.evrard import EvrardReference
from analysis.exact.sedov import sedov_solution
from analysis.exact.sod import solve_riemann
from analysis.snapshot import GAMMA, write_snapshot


def _noise(n: int, perturbation: float, seed: int) -> np.ndarray:
    return 1.0 + perturbation * np.random.default_rng(seed).standard_normal(n)


def sedov_fields(n: int = 20000, perturbation: float = 0.0, seed: int = 1) -> dict[str, Any]:
    """Uniform random particles in the unit box carrying the Sedov state at t = 0.05."""
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3))
    sol = sedov_solution(0.05)
    d = x - 0.5
    r = np.sqrt(np.sum(d * d, axis=1))
    p = sol.evaluate(r, "pressure") * _noise(n, perturbation, seed + 1)
    rho = sol.evaluate(r, "density")
    vr = sol.evaluate(r, "velocity")
    v = d / np.maximum(r, 1e-12)[:, None] * vr[:, None]
    return dict(coordinates=x, velocities=v, masses=np.full(n, 1.0 / n),
                densities=np.maximum(rho, 1e-3), pressures=p, time=0.05, box_size=(1, 1, 1))


def gresho_fields(n: int = 20000, perturbation: float = 0.0, seed: int = 2) -> dict[str, Any]:
    """Uniform random particles in the unit box with the stationary Gresho vortex."""
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3))
    d = x - 0.5
    big_r = np.hypot(d[:, 0], d[:, 1])
    vphi = gresho.azimuthal_velocity(big_r) * _noise(n, perturbation, seed + 1)
    safe = np.maximum(big_r, 1e-12)
    v = np.column_stack([-d[:, 1] / safe * vphi, d[:, 0] / safe * vphi, np.zeros(n)])
    p = gresho.pressure(big_r)
    return dict(coordinates=x, velocities=v, masses=np.full(n, 1.0 / n),
                densities=np.ones(n), pressures=p, time=1.0, box_size=(1, 1, 1))


def evrard_fields(reference: EvrardReference, n: int = 20000, perturbation: float = 0.0,
                  seed: int = 3) -> dict[str, Any]:
    """Particles with M(<r) = r^2 in a box of side 100, pressures from the reference."""
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.random(n))
    mu = 2 * rng.random(n) - 1
    phi = 2 * np.pi * rng.random(n)
    s = np.sqrt(1 - mu * mu)
    d = np.column_stack([r * s * np.cos(phi), r * s * np.sin(phi), r * mu])
    p = reference.interpolate("pressure", r) * _noise(n, perturbation, seed + 1)
    rho = reference.interpolate("density", r)
    v = d / r[:, None] * reference.interpolate("velocity", r)[:, None]
    return dict(coordinates=d + 50.0, velocities=v, masses=np.full(n, 1.0 / n),
                densities=rho, pressures=p, time=0.8, box_size=(100, 100, 100))


def sod_fields(n: int = 20000, perturbation: float = 0.0, seed: int = 4) -> dict[str, Any]:
    """Particles in the 2 x 0.5 x 0.5 tube with the exact Sod state at t = 0.2."""
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3)) * np.array([2.0, 0.5, 0.5])
    sol = solve_riemann()
    s = sol.sample(x[:, 0], 0.2)
    p = s["pressure"] * _noise(n, perturbation, seed + 1)
    v = np.column_stack([s["velocity"], np.zeros(n), np.zeros(n)])
    return dict(coordinates=x, velocities=v, masses=np.full(n, 0.25 / n),
                densities=s["density"], pressures=p, time=0.2, box_size=(2.0, 0.5, 0.5))


def write(path: Path, fields: dict[str, Any], scheme: str = "pu",
          kernel: str = "wendland-c2") -> Path:
    """Write the fields as a snapshot; u = P/((gamma-1) rho)."""
    fields = dict(fields)
    fields["internal_energies"] = fields["pressures"] / ((GAMMA - 1.0) * fields["densities"])
    write_snapshot(path, scheme=scheme, kernel=kernel, **fields)
    return path
