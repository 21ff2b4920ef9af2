"""The stress-suite ICs (ics noh, blast2, kh, noisy-glass, cold-collapse; hard sedov / sod)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from ics import GAMMA, blast2, cold_collapse, kh, noh, noisy_glass, sedov, sod
from ics.cli import main
from ics.hdf5_ic import read_particles

from .conftest import make_glass_file


def test_noh_velocity_field_is_unit_radial_infall() -> None:
    ps = noh.make_noh(16)
    centre = np.full(3, 2.0)
    offset = ps.pos - centre
    r = np.linalg.norm(offset, axis=1)
    assert r.max() < 1.0 and np.all(ps.pos > 0) and np.all(ps.pos < 4.0)
    np.testing.assert_allclose(np.linalg.norm(ps.vel, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.sum(ps.vel * offset, axis=1) / r, -1.0, rtol=1e-12)  # v = -r_hat
    # rho0 = 1: the mass is the sphere's volume to within the lattice's surface error
    assert ps.mass.sum() == pytest.approx(4 / 3 * math.pi, rel=0.05)
    assert np.all(ps.u * (GAMMA - 1) <= 1e-6 * 1.0000001)  # cold: P0 = 1e-6


def test_kh_mach_number_and_zero_momentum() -> None:
    ps = kh.make_kh(16, 4, mach=2.5)
    c_s = math.sqrt(GAMMA * (GAMMA - 1) * ps.u[0])  # rho = 1, P = (gamma - 1) u
    band = (ps.pos[:, 1] > 0.25) & (ps.pos[:, 1] < 0.75)
    jump = ps.vel[band, 0].mean() - ps.vel[~band, 0].mean()
    assert jump / c_s == pytest.approx(2.5, rel=1e-12)
    assert abs(np.sum(ps.mass[:, None] * ps.vel, axis=0)[0]) < 1e-12
    assert np.abs(ps.vel[:, 1]).max() <= 0.05 * jump * 2 + 1e-12
    assert ps.box[2] == pytest.approx(4 / 16)


def test_noisy_glass_noise_amplitude(tmp_path) -> None:
    glass_path = make_glass_file(str(tmp_path), 16)
    glass = read_particles(glass_path)
    ps = noisy_glass.make_noisy_glass(glass_path, 16, noise=0.1, seed=3)
    d = ps.pos - glass.pos
    d -= np.round(d)  # periodic unit box
    dx = 1 / 16
    assert np.abs(d).max() <= 0.1 * dx + 1e-15
    assert np.abs(d).max() > 0.099 * dx
    assert np.sqrt(np.mean(d**2)) == pytest.approx(0.1 * dx / math.sqrt(3), rel=0.03)
    assert np.all(ps.vel == 0) and ps.mass.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(ps.u, 1.0 / ((GAMMA - 1) * 1.0))


def test_blast2_mirrored_pressures() -> None:
    ps = blast2.make_blast2(20, 4)
    p = (GAMMA - 1) * ps.u  # rho = 1
    x = ps.pos[:, 0]
    close = dict(rtol=1e-12, atol=0)
    np.testing.assert_allclose(p[x < 0.1], 1000.0, **close)
    np.testing.assert_allclose(p[(x > 0.9) & (x < 1.1)], 100.0, **close)
    np.testing.assert_allclose(p[x > 1.9], 1000.0, **close)  # the mirror image of x < 0.1
    np.testing.assert_allclose(p[(x > 0.2) & (x < 0.8)], 0.01, **close)
    assert len(np.unique(np.round(p, 6))) == 3
    assert ps.box.tolist() == [2.0, 0.2, 0.2]


def test_cold_collapse_energies() -> None:
    ps = cold_collapse.make_cold_collapse(16, thermal_ratio=1e-3)
    assert ps.mass.sum() == pytest.approx(1.0)
    r = np.linalg.norm(ps.pos - 50.0, axis=1)
    assert r.max() < 1.0
    assert np.sum(ps.mass * ps.u) == pytest.approx(1e-3 * 0.6)
    assert cold_collapse.free_fall_time() == pytest.approx(1.1107, abs=1e-4)


def test_hard_sedov_and_sod_options(tmp_path) -> None:
    glass16 = make_glass_file(str(tmp_path), 16)
    glass8 = make_glass_file(str(tmp_path), 8, seed=2)
    ps = sedov.make_sedov(glass16, 16, energy=1000.0, p0=1e-10)
    hot = ps.u > 1.0
    assert hot.sum() == 15 and np.sum(ps.mass[hot] * ps.u[hot]) == pytest.approx(1000.0)
    np.testing.assert_allclose(ps.u[~hot] * (GAMMA - 1), 1e-10)
    tube = sod.make_sod(glass16, glass8, 8, p_left=1.0, p_right=1e-5)
    rho = np.where(tube.pos[:, 0] < 1.0, 1.0, 0.125)
    p = (GAMMA - 1) * rho * tube.u
    assert p.max() / p.min() == pytest.approx(1e5)


@pytest.mark.parametrize("command", [
    ["noh", "--n", "10"], ["blast2", "--n", "16", "--n-cross", "4"], ["kh", "--n", "12"],
    ["cold-collapse", "--n", "10"]])
def test_cli_writes_ic_and_params(tmp_path, command) -> None:
    ic, params = tmp_path / "ic.hdf5", tmp_path / "p.yml"
    assert main(command + ["--out-ic", str(ic), "--out-params", str(params), "--t-end", "0.25"]) == 0
    cfg = yaml.safe_load(params.read_text())
    assert cfg["TimeIntegration"]["time_end"] == 0.25
    assert all(t < 0.25 for t in cfg["Snapshots"]["output_list"])
    assert cfg["InitialConditions"]["periodic"] == (command[0] in ("blast2", "kh"))
    assert cfg["Gravity"]["enabled"] == (command[0] == "cold-collapse")
    assert read_particles(ic).n > 0


def test_cli_rejects_bad_noise(tmp_path, capsys) -> None:
    glass = make_glass_file(str(tmp_path), 8)
    code = main(["noisy-glass", "--glass", glass, "--n", "8", "--noise", "0.7",
                 "--out-ic", str(tmp_path / "a.hdf5"), "--out-params", str(tmp_path / "a.yml")])
    assert code == 1 and "noise" in capsys.readouterr().err
    assert not (tmp_path / "a.hdf5").exists()
