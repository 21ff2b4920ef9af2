"""Sedov similarity solution: check values, energy integral, r_s scaling."""

import math

import numpy as np
import pytest

from analysis.exact.sedov import sedov_solution, shock_radius_coefficient, similarity_profile


def test_check_values():
    s = sedov_solution(0.05)
    assert s.energy_integral == pytest.approx(0.49359, abs=1e-5)
    assert s.shock_radius == pytest.approx(0.34747, abs=1e-5)
    assert s.shock_speed == pytest.approx(2.7797, abs=1e-4)
    assert s.density[-1] == pytest.approx(4.0, abs=1e-9)
    assert s.velocity[-1] == pytest.approx(2.0848, abs=1e-4)
    assert s.pressure[-1] == pytest.approx(5.7952, abs=1e-4)
    assert s.pressure[0] == pytest.approx(1.7745, abs=1e-4)
    assert shock_radius_coefficient() == pytest.approx(1.15167, abs=1e-5)


def test_script_recipe():
    sim = similarity_profile(recipe="script")
    assert sim.energy_integral == pytest.approx(0.493598, abs=1e-6)
    s = sedov_solution(0.05, recipe="script")
    assert s.pressure[0] == pytest.approx(1.7761, abs=1e-4)


@pytest.mark.parametrize("t, energy, rho0", [(0.05, 1.0, 1.0), (0.2, 3.0, 0.5)])
def test_energy_integral_and_shock_radius(t, energy, rho0):
    s = sedov_solution(t, energy=energy, rho0=rho0)
    e = 0.5 * s.density * s.velocity**2 + s.pressure / (s.gamma - 1.0)
    integrand = e * 4.0 * math.pi * s.radius**2
    total = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(s.radius)))
    assert total == pytest.approx(energy, rel=1e-3)
    xi0 = 1.15167  # docs/physics.md 5.2
    assert s.shock_radius == pytest.approx(xi0 * (energy * t**2 / rho0) ** 0.2, rel=1e-5)
    assert shock_radius_coefficient() == pytest.approx(xi0, rel=1e-5)


def test_evaluate_is_ambient_outside_the_shock():
    s = sedov_solution(0.05)
    r = np.array([0.0, 0.2, s.shock_radius * 0.999, 0.4, 0.6])
    p = s.evaluate(r)
    assert p[3] == p[4] == pytest.approx(1e-6)
    assert p[0] == pytest.approx(1.7745, abs=1e-4)
    assert np.all(np.diff(s.radius) >= 0)
