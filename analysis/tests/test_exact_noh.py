"""The Noh solution: the textbook values and the Rankine-Hugoniot jump conditions at its shock."""

import numpy as np
import pytest

from analysis.exact.noh import NohSolution


def test_gamma_five_thirds_values() -> None:
    s = NohSolution(time=0.6)
    assert s.post_density == pytest.approx(64.0)
    assert s.shock_speed == pytest.approx(1.0 / 3.0)
    assert s.shock_radius == pytest.approx(0.2)
    assert s.post_pressure == pytest.approx(64.0 / 3.0)
    assert s.pre_density(np.array([s.shock_radius]))[0] == pytest.approx(16.0)


@pytest.mark.parametrize("gamma,nu,speed", [(5 / 3, 3, 1.0), (1.4, 3, 2.0), (5 / 3, 2, 0.5)])
def test_rankine_hugoniot(gamma: float, nu: int, speed: float) -> None:
    """Mass, momentum and energy fluxes through the moving shock are continuous."""
    s = NohSolution(time=1.3, gamma=gamma, speed=speed, nu=nu)
    rs, shock = s.shock_radius, s.shock_speed
    r1, r2 = rs * (1 + 1e-12), rs * (1 - 1e-12)
    rho1, v1, p1 = (float(s.evaluate(np.array([r1]), q)[0]) for q in ("density", "velocity", "pressure"))
    rho2, v2, p2 = (float(s.evaluate(np.array([r2]), q)[0]) for q in ("density", "velocity", "pressure"))
    e1, e2 = 0.0, p2 / ((gamma - 1) * rho2)
    w1, w2 = v1 - shock, v2 - shock  # velocities in the shock frame
    assert rho1 * w1 == pytest.approx(rho2 * w2, rel=1e-9)
    assert p1 + rho1 * w1**2 == pytest.approx(p2 + rho2 * w2**2, rel=1e-9)
    h1 = e1 + p1 / rho1 + 0.5 * w1**2
    h2 = e2 + p2 / rho2 + 0.5 * w2**2
    assert h1 == pytest.approx(h2, rel=1e-9)


def test_profile_shape() -> None:
    s = NohSolution(time=0.6)
    r = np.array([0.05, 0.19, 0.21, 0.4])
    rho = s.evaluate(r)
    assert rho[0] == rho[1] == pytest.approx(64.0)
    np.testing.assert_allclose(rho[2:], (1 + 0.6 / r[2:]) ** 2)
    np.testing.assert_array_equal(s.evaluate(r, "velocity"), [0, 0, -1, -1])
