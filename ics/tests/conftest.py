"""Shared fixtures: small synthetic glasses made by `ics grid` (lattices)."""
from __future__ import annotations

import os

import numpy as np
import pytest

from ics.grid import make_grid
from ics.hdf5_ic import ParticleSet, write_ic

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def make_glass_file(directory: str, n_side: int, velocity: float = 0.0, seed: int = 1) -> str:
    """Write a jittered lattice (optionally with random velocities of rms ~ velocity)."""
    ps = make_grid(n_side, jitter=0.05, seed=seed)
    if velocity:
        ps.vel = np.random.default_rng(seed).normal(0.0, velocity, size=ps.pos.shape)
    path = os.path.join(directory, f"glass_{n_side}.hdf5")
    write_ic(path, ps)
    return path


@pytest.fixture
def glass8(tmp_path) -> str:
    return make_glass_file(str(tmp_path), 8)


@pytest.fixture
def glass16(tmp_path) -> str:
    return make_glass_file(str(tmp_path), 16)


def check_common(ps: ParticleSet, n: int, box, total_mass: float) -> None:
    """Particle count, box, positions inside it, unique IDs 1..N, total mass, mean density."""
    box = np.asarray(box, dtype=float)
    assert ps.n == n
    np.testing.assert_allclose(ps.box, box, rtol=0, atol=0)
    assert np.all(ps.pos >= 0.0) and np.all(ps.pos < box)
    assert ps.ids.dtype == np.uint64
    assert np.array_equal(np.sort(ps.ids), np.arange(1, n + 1, dtype=np.uint64))
    assert len(np.unique(ps.ids)) == n
    assert ps.mass.sum() == pytest.approx(total_mass, rel=1e-12)
    assert ps.mass.sum() / box.prod() == pytest.approx(total_mass / box.prod(), rel=1e-12)
    assert np.all(ps.h > 0) and np.all(ps.u >= 0)


def total_energy(ps: ParticleSet) -> float:
    """Thermal plus kinetic energy of ``ps``."""
    return float(np.sum(ps.mass * ps.u) + 0.5 * np.sum(ps.mass * np.sum(ps.vel**2, axis=1)))
