"""Gresho vortex: pressure balances the centrifugal term; continuity."""

import numpy as np
import pytest

from analysis.exact.gresho import OUTER_PRESSURE, azimuthal_velocity, pressure


def test_radial_balance():
    r = np.linspace(0.01, 0.6, 6001)
    r = r[(np.abs(r - 0.2) > 1e-3) & (np.abs(r - 0.4) > 1e-3)]
    h = 1e-6
    dpdr = (pressure(r + h) - pressure(r - h)) / (2 * h)
    np.testing.assert_allclose(dpdr, azimuthal_velocity(r) ** 2 / r, rtol=1e-6, atol=1e-6)


def test_continuity_and_values():
    for r0 in (0.2, 0.4):
        lo, hi = pressure(np.array([r0 - 1e-12, r0 + 1e-12]))
        assert lo == pytest.approx(hi, abs=1e-9)
        vl, vh = azimuthal_velocity(np.array([r0 - 1e-12, r0 + 1e-12]))
        assert vl == pytest.approx(vh, abs=1e-9)
    assert azimuthal_velocity(np.array([0.2]))[0] == pytest.approx(1.0)
    assert pressure(np.array([0.0]))[0] == pytest.approx(5.0)
    assert pressure(np.array([0.5]))[0] == pytest.approx(OUTER_PRESSURE)
    assert pressure(np.array([0.5]), background=2.0)[0] == pytest.approx(OUTER_PRESSURE + 2.0)
