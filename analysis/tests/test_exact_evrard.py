"""1D Evrard solver: mass and energy conservation, file round trip, indicative values."""

import numpy as np
import pytest

from analysis.exact.evrard import (
    EvrardParams,
    _Grid,
    advance,
    initial_state,
    read_reference,
    run,
)


def test_mass_and_energy_conservation_short_run():
    params = EvrardParams(n_shells=200, t_end=0.8)
    grid = _Grid(params)
    state = initial_state(grid)
    e0 = grid.energies(state)
    assert e0.potential == pytest.approx(-2.0 / 3.0, rel=5e-3)
    while state.time < params.t_end:
        advance(grid, state, min(grid.timestep(state), params.t_end - state.time))
    # Lagrangian shells keep their mass by construction as long as they do not cross;
    # check that, and that the mass in the final density field is still M = 1.
    assert np.all(np.diff(state.radius) > 0)
    rho = grid.dm / grid.shell_volumes(state.radius)
    r3 = state.radius**3
    assert np.sum(rho * 4.0 * np.pi / 3.0 * (r3[1:] - r3[:-1])) == pytest.approx(1.0, rel=1e-12)
    e1 = grid.energies(state)
    assert abs(e1.total - e0.total) / abs(e0.total) < 1e-3
    assert e1.kinetic > 0.3  # the collapse did happen


def test_output_profile_mass(evrard_reference_file):
    ref = read_reference(evrard_reference_file)
    integrand = 4.0 * np.pi * ref.radius**2 * ref.density
    mass = np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(ref.radius))
    assert mass == pytest.approx(1.0, abs=0.02)


def test_reference_file_and_indicative_values(evrard_reference_file):
    ref = read_reference(evrard_reference_file)
    assert ref.metadata["n_shells"] == "400"
    assert "generator" in ref.metadata and "evrard1d" in ref.metadata["generator"]
    assert float(ref.metadata["relative_energy_error"]) < 1e-3
    # Indicative values of docs/physics.md 5.4 (N_s = 16000); 400 shells are already close.
    r = np.array([0.3, 0.5])
    np.testing.assert_allclose(ref.interpolate("density", r), [1.056, 0.408], rtol=0.01)
    np.testing.assert_allclose(ref.interpolate("velocity", r), [-1.224, -0.999], rtol=0.01)
    np.testing.assert_allclose(ref.interpolate("pressure", r), [0.0953, 0.0229], rtol=0.01)


def test_energies_at_t_0_8():
    result = run(EvrardParams(n_shells=300))
    e = result.energies_final
    assert e.kinetic == pytest.approx(0.413, abs=0.01)
    assert e.thermal == pytest.approx(0.468, abs=0.01)
    assert e.potential == pytest.approx(-1.497, abs=0.015)
    assert result.relative_energy_error < 1e-3
