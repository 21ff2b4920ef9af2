"""`ics glass-tile`: k^3 copies of a periodic M^3 glass (ics/tiled_glass.py)."""
from __future__ import annotations

import numpy as np
import pytest

from ics import ICError
from ics.cli import main
from ics.grid import make_grid
from ics.hdf5_ic import read_particles, write_ic
from ics.kernels import get_kernel
from ics.quality import glass_quality, sph_density
from ics.tiled_glass import tile_glass


def _sorted_rows(pos: np.ndarray) -> np.ndarray:
    return pos[np.lexsort(pos.T[::-1])]


def test_tiled_lattice_is_the_finer_lattice() -> None:
    # An unjittered 4^3 lattice tiled 3^3 times is the 12^3 lattice: same positions, masses, h.
    tiled = tile_glass(make_grid(4, jitter=0.0), 3)
    fine = make_grid(12, jitter=0.0)
    assert tiled.n == fine.n == 12**3
    np.testing.assert_allclose(_sorted_rows(tiled.pos), _sorted_rows(fine.pos), atol=1e-14)
    np.testing.assert_allclose(tiled.mass, fine.mass, rtol=1e-14)
    np.testing.assert_allclose(tiled.h, fine.h, rtol=1e-12)
    assert tiled.mass.sum() == pytest.approx(make_grid(4).mass.sum(), rel=1e-14)
    assert np.array_equal(tiled.ids, np.arange(1, 12**3 + 1, dtype=np.uint64))
    assert np.all((tiled.pos >= 0) & (tiled.pos < 1))


def test_tiled_density_equals_the_base_glass_density() -> None:
    # A periodic set tiled k times is the base set scaled by 1/k around every particle, and
    # rho = sum m W(r, h) is invariant under (m, r, h) -> (m/k^3, r/k, h/k) (docs/physics.md 1.5):
    # each copy of particle i has particle i's density, to rounding.
    base = make_grid(6, jitter=0.15, seed=3)   # a strongly disordered periodic set
    tiled = tile_glass(base, 2)
    kernel = get_kernel("wendland-c2")
    rho_base = sph_density(base, kernel)
    rho_tiled = sph_density(tiled, kernel)
    np.testing.assert_allclose(rho_tiled, np.tile(rho_base, 8), rtol=1e-10)
    assert rho_base.std() / rho_base.mean() > 1e-3   # the test is not trivial


def test_cli_writes_the_tiled_glass_and_its_quality_matches(tmp_path) -> None:
    base = make_grid(6, jitter=0.15, seed=1)
    base.vel = np.full((base.n, 3), 0.01)
    write_ic(tmp_path / "g6.hdf5", base)
    out = tmp_path / "g12.hdf5"
    assert main(["glass-tile", "--glass", str(tmp_path / "g6.hdf5"), "--copies", "2",
                 "--n", "12", "--out", str(out)]) == 0
    tiled = read_particles(out)
    assert tiled.n == 12**3
    q_base = glass_quality(tmp_path / "g6.hdf5", "wendland-c2")
    q_tiled = glass_quality(out, "wendland-c2")
    assert q_tiled["density_rel_scatter"] == pytest.approx(q_base["density_rel_scatter"], rel=1e-9)
    assert q_tiled["kinetic_energy_per_mass"] == pytest.approx(q_base["kinetic_energy_per_mass"])


def test_cli_rejects_a_wrong_size_and_writes_nothing(tmp_path, capsys) -> None:
    write_ic(tmp_path / "g6.hdf5", make_grid(6))
    out = tmp_path / "g16.hdf5"
    assert main(["glass-tile", "--glass", str(tmp_path / "g6.hdf5"), "--copies", "2",
                 "--n", "16", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "g6.hdf5" in err[0] and "--n 16" in err[0]
    assert not out.exists()
    with pytest.raises(ICError):
        tile_glass(make_grid(4), 0)
