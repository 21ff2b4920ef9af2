"""L1 norms: zero for snapshots built from the exact solution, larger when perturbed."""

import numpy as np
import pytest

from analysis.exact.evrard import read_reference
from analysis.norms import compare, l1_norm, region_norms
from analysis.snapshot import load_snapshot
from analysis.tests import synthetic


def test_l1_norm_definition():
    assert l1_norm(np.array([1.0, 2.0, 4.0]), np.array([1.0, 1.0, 1.0])) == pytest.approx(4.0 / 3)
    assert np.isnan(l1_norm(np.array([]), np.array([])))


def _norms(tmp_path, test, fields, reference=None, **kw):
    path = synthetic.write(tmp_path / f"{test}.hdf5", fields)
    return region_norms(compare(test, load_snapshot(path), reference, **kw))


@pytest.mark.parametrize("test", ["sedov", "gresho", "sod"])
def test_exact_snapshot_has_zero_norm_and_perturbed_grows(tmp_path, test):
    builder = getattr(synthetic, f"{test}_fields")
    exact = _norms(tmp_path, test, builder(n=5000))
    small = _norms(tmp_path, test, builder(n=5000, perturbation=0.01))
    large = _norms(tmp_path, test, builder(n=5000, perturbation=0.05))
    for name, rn in exact.items():
        assert rn.n_particles > 0
        assert rn.l1 < 1e-9, name
        assert small[name].l1 > 1e-4
        assert large[name].l1 > 3.0 * small[name].l1


def test_evrard_norm(tmp_path, evrard_reference_file):
    ref = read_reference(evrard_reference_file)
    exact = _norms(tmp_path, "evrard", synthetic.evrard_fields(ref, n=5000), ref)
    pert = _norms(tmp_path, "evrard", synthetic.evrard_fields(ref, n=5000, perturbation=0.02), ref)
    assert exact["shell"].l1 < 1e-9
    assert pert["shell"].l1 > 1e-4
    assert exact["shell"].region.lo == 0.05 and exact["shell"].region.hi == 0.9


def test_regions(tmp_path):
    sod = _norms(tmp_path, "sod", synthetic.sod_fields(n=5000))
    assert set(sod) == {"rarefaction", "contact", "shock", "tube"}
    assert sod["shock"].region.lo == pytest.approx(1.368895 - 0.05, abs=1e-6)
    assert sod["rarefaction"].region.hi == pytest.approx(0.966120 + 0.05, abs=1e-6)
    assert (sod["tube"].region.lo, sod["tube"].region.hi) == (0.26, 1.63)
    sedov = _norms(tmp_path, "sedov", synthetic.sedov_fields(n=2000))
    assert (sedov["shell"].region.lo, sedov["shell"].region.hi) == (0.2, 0.45)
    gresho = _norms(tmp_path, "gresho", synthetic.gresho_fields(n=2000))
    assert (gresho["annulus"].region.lo, gresho["annulus"].region.hi) == (0.02, 0.6)


def test_variants_differ(tmp_path):
    # The script's Sod shock sits 0.004 further out, so an exact snapshot scores > 0.
    script = _norms(tmp_path, "sod", synthetic.sod_fields(n=5000), sod_variant="script")
    assert script["shock"].l1 > 1e-3
    spherical = _norms(tmp_path, "gresho", synthetic.gresho_fields(n=5000), gresho_radius="spherical")
    assert spherical["annulus"].l1 > 1e-3
