"""`ics grid`, glass extraction and glass quality (docs/physics.md 5.1, 1.3)."""
from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from scipy import integrate

from ics.glass import crossing_time, extract_glass
from ics.grid import make_grid
from ics.hdf5_ic import ParticleSet, read_particles, write_ic
from ics.kernels import KERNEL_TABLE, get_kernel
from ics.quality import glass_quality, sph_density

from .conftest import check_common, total_energy


def test_grid_state() -> None:
    ps = make_grid(8, jitter=1e-3, seed=3)
    check_common(ps, 512, [1, 1, 1], 2.0)
    np.testing.assert_allclose(ps.u, 0.75)
    np.testing.assert_allclose(ps.h, 1.2349 / 8)
    assert total_energy(ps) == pytest.approx(1.5, rel=1e-12)
    assert np.all(ps.vel == 0)
    exact = make_grid(8, jitter=0.0)
    offset = ps.pos - exact.pos
    assert 0 < np.abs(offset).max() <= 1e-3 / 8
    assert np.array_equal(ps.pos, make_grid(8, jitter=1e-3, seed=3).pos)
    assert not np.array_equal(ps.pos, make_grid(8, jitter=1e-3, seed=4).pos)
    np.testing.assert_allclose(np.sort(np.unique(exact.pos[:, 0])), (np.arange(8) + 0.5) / 8)


def test_ic_layout(tmp_path) -> None:
    path = tmp_path / "g.hdf5"
    write_ic(path, make_grid(4))
    with h5py.File(path, "r") as f:
        hdr = f["Header"].attrs
        np.testing.assert_array_equal(hdr["BoxSize"], [1, 1, 1])
        assert hdr["NumPart_Total"].dtype == np.uint32
        assert list(hdr["NumPart_Total"]) == [64, 0, 0, 0, 0, 0]
        assert list(hdr["NumPart_ThisFile"]) == [64, 0, 0, 0, 0, 0]
        assert list(hdr["NumPart_Total_HighWord"]) == [0] * 6
        assert list(hdr["MassTable"]) == [0.0] * 6
        assert hdr["Time"] == 0 and hdr["Dimension"] == 3
        assert hdr["Flag_Entropy_ICs"] == 0 and hdr["NumFilesPerSnapshot"] == 1
        g = f["PartType0"]
        assert g["Coordinates"].shape == (64, 3) and g["Coordinates"].dtype == np.float64
        assert g["ParticleIDs"].dtype == np.uint64
        for name in ("Velocities", "Masses", "SmoothingLength", "InternalEnergy"):
            assert g[name].dtype == np.float64


@pytest.mark.parametrize("name", list(KERNEL_TABLE))
def test_kernel_normalisation(name: str) -> None:
    kernel = get_kernel(name)
    h = 0.7
    total, _ = integrate.quad(lambda r: 4 * math.pi * r * r * float(kernel.w(r, h)), 0,
                              kernel.gamma_k * h, points=[kernel.gamma_k * h / 3,
                                                          kernel.gamma_k * h / 2,
                                                          2 * kernel.gamma_k * h / 3], limit=200)
    assert total == pytest.approx(1.0, rel=1e-8)
    assert float(kernel.w(kernel.gamma_k * h, h)) == 0.0


def test_neighbour_numbers() -> None:
    assert get_kernel("cubic-spline").neighbour_number(1.2348) == pytest.approx(48.00, abs=0.01)
    assert get_kernel("quintic-spline").neighbour_number(1.2348) == pytest.approx(83.49, abs=0.01)
    assert get_kernel("wendland-c2").neighbour_number(1.2348) == pytest.approx(57.27, abs=0.01)


def _brute_density(ps: ParticleSet, kernel) -> np.ndarray:
    d = ps.pos[:, None, :] - ps.pos[None, :, :]
    d -= ps.box * np.round(d / ps.box)
    r = np.linalg.norm(d, axis=2)
    return np.sum(ps.mass[None, :] * kernel.w(r, ps.h[:, None]), axis=1)


@pytest.mark.parametrize("name", list(KERNEL_TABLE))
def test_sph_density_matches_brute_force(name: str) -> None:
    rng = np.random.default_rng(5)
    n = 300
    ps = make_grid(1)
    ps = ParticleSet(box=np.array([1.0, 0.8, 1.2]), pos=rng.random((n, 3)) * [1.0, 0.8, 1.2],
                     vel=np.zeros((n, 3)), mass=rng.uniform(0.5, 1.5, n),
                     h=rng.uniform(0.05, 0.25, n), u=np.ones(n),
                     ids=np.arange(1, n + 1, dtype=np.uint64))
    kernel = get_kernel(name)
    np.testing.assert_allclose(sph_density(ps, kernel), _brute_density(ps, kernel), rtol=1e-10)


def test_quality_of_lattice_and_noisy_glass(tmp_path) -> None:
    lattice = tmp_path / "lattice.hdf5"
    write_ic(lattice, make_grid(12, jitter=0.0))
    q = glass_quality(lattice, "wendland-c2")
    assert q["num_particles"] == 12**3
    assert q["density_rel_scatter"] < 1e-12
    assert q["density_mean"] == pytest.approx(2.0, rel=0.03)
    assert q["kinetic_energy_per_mass"] == 0.0
    assert q["lattice_order"] == pytest.approx(1.0)
    noisy_ps = make_grid(12, jitter=0.2, seed=2)
    noisy_ps.vel[:] = [0.1, 0.0, 0.0]
    noisy = tmp_path / "noisy.hdf5"
    write_ic(noisy, noisy_ps)
    q2 = glass_quality(noisy, "cubic")
    assert q2["density_rel_scatter"] > 1e-3
    assert q2["kinetic_energy_per_mass"] == pytest.approx(0.005)
    assert q2["lattice_order"] < 0.9


def test_extract_glass_from_snapshot(tmp_path) -> None:
    """A snapshot in the engine's layout (plural names, shuffled order, positions slightly
    outside the box) becomes a glass in the IC layout, sorted by ID."""
    grid = make_grid(4, jitter=0.01)
    rng = np.random.default_rng(0)
    order = rng.permutation(grid.n)
    snap = tmp_path / "glass_0001.hdf5"
    pos = grid.pos[order].copy()
    pos[0, 0] = 1.0 + 1e-3
    vel = rng.normal(size=(grid.n, 3))[order]
    with h5py.File(snap, "w") as f:
        f.create_group("Header").attrs["BoxSize"] = np.ones(3)
        g = f.create_group("PartType0")
        g["Coordinates"] = pos
        g["Velocities"] = vel
        g["Masses"] = grid.mass[order]
        g["SmoothingLengths"] = grid.h[order] * 1.01
        g["InternalEnergies"] = grid.u[order] * 1.1
        g["Densities"] = np.ones(grid.n)
        g["ParticleIDs"] = grid.ids[order]
    out = tmp_path / "glass.hdf5"
    write_ic(out, extract_glass(snap))
    glass = read_particles(out)
    check_common(glass, 64, [1, 1, 1], 2.0)
    assert np.array_equal(glass.ids, np.arange(1, 65, dtype=np.uint64))
    np.testing.assert_allclose(glass.h, grid.h * 1.01)
    np.testing.assert_allclose(glass.u, grid.u * 1.1)
    inverse = np.argsort(order)
    np.testing.assert_allclose(glass.vel, vel[inverse])
    expected = pos[inverse] % 1.0
    np.testing.assert_allclose(glass.pos, expected, atol=1e-15)


def test_crossing_time() -> None:
    grid = make_grid(16)
    assert crossing_time(grid) == pytest.approx((1 / 16) / math.sqrt(5 / 3 * 1 / 2))
