"""Shared fixtures: a small Evrard reference computed once per session."""

from __future__ import annotations

import pytest

from analysis.exact.evrard import EvrardParams, run, write_reference


@pytest.fixture(scope="session")
def evrard_reference_file(tmp_path_factory: pytest.TempPathFactory):
    """A 400-shell Evrard reference at t = 0.8 (about 0.1 s), written to a temp file."""
    path = tmp_path_factory.mktemp("evrard") / "evrard_reference.txt"
    write_reference(path, run(EvrardParams(n_shells=400)))
    return path
