"""Exact Riemann solver against Toro's tables and the docs/physics.md 5.5 check values."""

import numpy as np
import pytest

from analysis.exact.sod import State, script_solution, solve_riemann


def test_toro_test1_gamma_1_4():
    sol = solve_riemann(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), gamma=1.4)
    assert sol.p_star == pytest.approx(0.30313, abs=1e-5)
    assert sol.u_star == pytest.approx(0.92745, abs=1e-5)
    assert sol.rho_star_left == pytest.approx(0.42632, abs=1e-5)
    assert sol.rho_star_right == pytest.approx(0.26557, abs=1e-5)


@pytest.mark.parametrize(
    "left, right, p_star, u_star",
    [
        (State(1.0, -2.0, 0.4), State(1.0, 2.0, 0.4), 0.00189, 0.0),  # Toro test 2
        (State(1.0, 0.0, 1000.0), State(1.0, 0.0, 0.01), 460.894, 19.5975),  # test 3
        (State(5.99924, 19.5975, 460.894), State(5.99242, -6.19633, 46.0950), 1691.64, 8.68975),
    ],
)
def test_toro_other_tests(left, right, p_star, u_star):
    sol = solve_riemann(left, right, gamma=1.4)
    assert sol.p_star == pytest.approx(p_star, rel=1e-4, abs=1e-5)
    assert sol.u_star == pytest.approx(u_star, rel=1e-4, abs=1e-5)


def test_sod_gamma_5_3_table():
    sol = solve_riemann()
    assert sol.p_star == pytest.approx(0.293945, abs=1e-6)
    assert sol.u_star == pytest.approx(0.841195, abs=1e-6)
    assert sol.rho_star_left == pytest.approx(0.479689, abs=1e-6)
    assert sol.rho_star_right == pytest.approx(0.229806, abs=1e-6)
    assert sol.wave_speeds()["right_head"] == pytest.approx(1.844473, abs=1e-6)
    assert sol.sound_speed(sol.left) == pytest.approx(1.290994, abs=1e-6)
    pos = sol.feature_positions(0.2)
    assert pos["rarefaction_head"] == pytest.approx(0.741801, abs=1e-6)
    assert pos["rarefaction_tail"] == pytest.approx(0.966120, abs=1e-6)
    assert pos["contact"] == pytest.approx(1.168239, abs=1e-6)
    assert pos["shock"] == pytest.approx(1.368895, abs=1e-6)


def test_newton_converged_to_1e_12():
    sol = solve_riemann()
    g = sol.gamma
    from analysis.exact.sod import _pressure_function

    fl, _ = _pressure_function(sol.p_star, sol.left, g)
    fr, _ = _pressure_function(sol.p_star, sol.right, g)
    assert abs(fl + fr) < 1e-12


def test_sampled_profile_is_continuous_except_at_contact_and_shock():
    sol = solve_riemann()
    pos = sol.feature_positions(0.2)
    eps = 1e-9
    for name in ("rarefaction_head", "rarefaction_tail", "contact"):
        p = sol.sample(np.array([pos[name] - eps, pos[name] + eps]), 0.2)["pressure"]
        assert p[0] == pytest.approx(p[1], abs=1e-6)
    p = sol.sample(np.array([pos["shock"] - eps, pos["shock"] + eps]), 0.2)["pressure"]
    assert p[0] == pytest.approx(sol.p_star) and p[1] == pytest.approx(0.1)
    far = sol.sample(np.array([0.3, 1.6]), 0.2)
    assert far["density"].tolist() == [1.0, 0.125]


def test_paper_script_variant():
    sc = script_solution(0.2)
    assert sc.p_star == pytest.approx(0.295456, abs=1e-6)
    assert sc.positions["shock"] == pytest.approx(1.37315, abs=1e-5)
    assert sc.x.size == 1000
