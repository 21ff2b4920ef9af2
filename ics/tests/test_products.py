"""Sedov, Gresho, Sod and Evrard ICs (docs/physics.md 5.2-5.5)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from ics import GAMMA
from ics import gresho, sedov, sod
from ics.evrard import make_evrard
from ics.hdf5_ic import read_particles, write_ic
from ics.kernels import get_kernel
from ics.quality import sph_density

from .conftest import check_common, make_glass_file, total_energy


def test_sedov(glass16) -> None:
    ps = sedov.make_sedov(glass16, 16)
    n = 16**3
    check_common(ps, n, [1, 1, 1], 1.0)
    m = 1.0 / n
    u0 = 1e-6 / ((GAMMA - 1.0) * 1.0)
    assert total_energy(ps) == pytest.approx(1.0 + (n - 15) * m * u0, rel=1e-12)
    assert np.all(ps.vel == 0)
    glass = read_particles(glass16)
    np.testing.assert_allclose(ps.h, 0.3 * glass.h)
    hottest = np.argsort(-ps.u, kind="stable")[:15]
    dist = np.linalg.norm(ps.pos - 0.5, axis=1)
    nearest = np.argsort(dist, kind="stable")[:15]
    assert set(hottest) == set(nearest)
    np.testing.assert_allclose(ps.mass[hottest] * ps.u[hottest], 1.0 / 15)
    assert dist[hottest].max() <= np.delete(dist, hottest).min()
    assert np.count_nonzero(ps.u > 1e-3) == 15


def test_gresho_profile_balances_centrifugal_term() -> None:
    """dP/dR = rho0 v_phi^2 / R, checked by finite differences away from the kinks, and P is
    continuous at R = 0.2 and 0.4."""
    r = np.linspace(0.005, 0.6, 2000)
    r = r[(np.abs(r - 0.2) > 2e-3) & (np.abs(r - 0.4) > 2e-3)]
    eps = 1e-6
    dpdr = (gresho.pressure(r + eps) - gresho.pressure(r - eps)) / (2 * eps)
    np.testing.assert_allclose(dpdr, 1.0 * gresho.v_phi(r) ** 2 / r, rtol=1e-6, atol=1e-6)
    for edge in (0.2, 0.4):
        assert gresho.pressure(edge - 1e-12) == pytest.approx(gresho.pressure(edge), abs=1e-9)
        assert gresho.v_phi(edge - 1e-12) == pytest.approx(gresho.v_phi(edge), abs=1e-9)
    assert gresho.pressure(0.5) == pytest.approx(3 + 4 * math.log(2))


def test_gresho(glass16) -> None:
    ps = gresho.make_gresho(glass16, 16)
    n = 16**3
    check_common(ps, n, [1, 1, 1], 1.0)
    dx, dy = ps.pos[:, 0] - 0.5, ps.pos[:, 1] - 0.5
    radius = np.hypot(dx, dy)
    vphi = (-dy * ps.vel[:, 0] + dx * ps.vel[:, 1]) / radius
    np.testing.assert_allclose(vphi, gresho.v_phi(radius), atol=1e-12)
    np.testing.assert_allclose(dx * ps.vel[:, 0] + dy * ps.vel[:, 1], 0, atol=1e-12)
    assert np.all(ps.vel[:, 2] == 0)
    np.testing.assert_allclose((GAMMA - 1) * 1.0 * ps.u, gresho.pressure(radius))
    # Total energy against the continuum integral over the unit box (midpoint rule, 2000^2).
    c = (np.arange(2000) + 0.5) / 2000 - 0.5
    rr = np.hypot(*np.meshgrid(c, c))
    exact = np.mean(gresho.pressure(rr) / (GAMMA - 1) + 0.5 * gresho.v_phi(rr) ** 2)
    assert total_energy(ps) == pytest.approx(exact, rel=0.01)
    assert total_energy(ps) == pytest.approx(
        np.sum(ps.mass * (gresho.pressure(radius) / (GAMMA - 1) + 0.5 * gresho.v_phi(radius) ** 2)))


@pytest.mark.parametrize("zero_velocities", [False, True])
def test_sod(tmp_path, zero_velocities: bool) -> None:
    high = make_glass_file(str(tmp_path), 16, velocity=1e-2, seed=1)
    low = make_glass_file(str(tmp_path), 8, velocity=1e-2, seed=2)
    ps = sod.make_sod(high, low, 8, zero_velocities=zero_velocities)
    n_l, n_r = 2 * 16**3, 2 * 8**3
    total_mass = 1.0 * 0.25 + 0.125 * 0.25
    check_common(ps, n_l + n_r, [2.0, 0.5, 0.5], total_mass)
    left = ps.pos[:, 0] < 1.0
    assert np.count_nonzero(left) == n_l and np.count_nonzero(~left) == n_r
    assert np.all(ps.mass == ps.mass[0])  # equal masses on both sides
    assert ps.mass[left].sum() == pytest.approx(0.25) and ps.mass[~left].sum() == pytest.approx(1 / 32)
    # Number (hence mass) density ratio 8, and the SPH density ratio 8 away from the interfaces.
    assert (n_l / 0.25) / (n_r / 0.25) == 8
    rho = sph_density(ps, get_kernel("wendland-c2"))
    x = ps.pos[:, 0]
    rho_l = rho[(x > 0.2) & (x < 0.8)].mean()
    rho_r = rho[(x > 1.2) & (x < 1.8)].mean()
    assert rho_l / rho_r == pytest.approx(8.0, rel=0.02)
    assert rho_l == pytest.approx(1.0, rel=0.05)
    np.testing.assert_allclose((GAMMA - 1) * 1.0 * ps.u[left], 1.0)
    np.testing.assert_allclose((GAMMA - 1) * 0.125 * ps.u[~left], 0.1)
    glass_h = read_particles(high)
    assert np.allclose(ps.h[:16**3], 0.5 * glass_h.h)
    np.testing.assert_allclose(ps.pos[:16**3], 0.5 * glass_h.pos)
    np.testing.assert_allclose(ps.pos[16**3:n_l], 0.5 * glass_h.pos + [0.5, 0, 0])
    if zero_velocities:
        assert np.all(ps.vel == 0)
    else:
        np.testing.assert_allclose(ps.vel[:16**3], 0.5 * glass_h.vel)
        np.testing.assert_allclose(ps.vel[n_l:n_l + 8**3], 0.5 * read_particles(low).vel)
    expected = 0.25 * 1.5 + 0.25 * 0.125 * 1.2 + 0.5 * np.sum(ps.mass * np.sum(ps.vel**2, axis=1))
    assert total_energy(ps) == pytest.approx(expected, rel=1e-12)


def test_sod_rejects_wrong_glasses(glass8) -> None:
    from ics import ICError
    with pytest.raises(ICError, match="expected 16"):
        sod.make_sod(glass8, glass8, 8)


def test_evrard(tmp_path) -> None:
    ps = make_evrard(16)
    n = 16**3
    check_common(ps, n, [100, 100, 100], 1.0)
    r = np.linalg.norm(ps.pos - 50.0, axis=1)
    assert r.max() < 1.0
    np.testing.assert_allclose(ps.u, 0.05)
    np.testing.assert_allclose(ps.h, 2.0 / 16)
    assert total_energy(ps) == pytest.approx(0.05, rel=1e-12)
    # M(<r) = r^2: r^2 is uniform on [0, 1] (Kolmogorov-Smirnov).
    ks = stats.kstest(r**2, "uniform")
    assert ks.statistic < 1.36 / math.sqrt(n) * 1.5 and ks.pvalue > 1e-3
    # Isotropy: cos(theta) uniform on [-1, 1], centre of mass at the centre.
    cos_t = (ps.pos[:, 2] - 50.0) / r
    assert stats.kstest((cos_t + 1) / 2, "uniform").pvalue > 1e-3
    np.testing.assert_allclose(np.average(ps.pos, axis=0, weights=ps.mass), 50.0, atol=0.05)
    # Mean density inside r < 1/2: M(<1/2) / V(1/2) = 0.25 / (pi/6).
    inside = np.count_nonzero(r < 0.5) / n
    assert inside == pytest.approx(0.25, abs=4 * math.sqrt(0.25 * 0.75 / n))


def test_evrard_seed_reproducible(tmp_path) -> None:
    paths = [tmp_path / f"e{k}.hdf5" for k in range(3)]
    write_ic(paths[0], make_evrard(6))
    write_ic(paths[1], make_evrard(6))
    write_ic(paths[2], make_evrard(6, seed=7))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    a, c = read_particles(paths[0]), read_particles(paths[2])
    assert not np.array_equal(a.pos, c.pos)
