"""What several pipeline test modules share: the tiny study (configs/tiny.yaml), run once per session,
and the start of the long fixture work (background.py) as soon as the tests are collected.

test_pipeline.py checks the tiny study's outputs, report and replanning; test_slurm.py runs du's half
of it through the SLURM profile and compares with this local run bit for bit. Tests that use it must
leave its directory as they found it (a scheme file edited for a dry run is restored)."""

from __future__ import annotations

import time

import background
import pytest
import yaml
from study_config import private_config, snakemake_cmd

TINY_TIMEOUT = 1500  # seconds


@background.early("tiny_study", rank=2)
def _tiny_study(tmp_path_factory) -> dict:
    """The tiny study run once locally (--cores 2) in a private working directory."""
    tmp = tmp_path_factory.mktemp("tiny_study")
    config = private_config(tmp, "tiny")
    start = time.time()
    proc = background.run(snakemake_cmd(tmp, config, "--cores", "2"), timeout=TINY_TIMEOUT, cwd=tmp)
    elapsed = time.time() - start
    (tmp / "snakemake.out").write_text(proc.stdout + proc.stderr)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-5000:]
    cfg = yaml.safe_load(config.read_text())
    return {"dir": tmp, "config": config, "cfg": cfg, "results": tmp / "results" / cfg["study"],
            "elapsed": elapsed}


@pytest.fixture(scope="session")
def tiny_study(tmp_path_factory) -> dict:
    return background.result("tiny_study", tmp_path_factory)


def pytest_collection_modifyitems(session, config, items):
    """The tests that wait for early work run after the others (which run while it goes on), those
    waiting for work that ends sooner first."""
    ranks = {id(item): background.rank(item.fixturenames) for item in items}
    waiting = sorted((item for item in items if ranks[id(item)] is not None), key=lambda item: ranks[id(item)])
    if waiting:
        items[:] = [item for item in items if ranks[id(item)] is None] + waiting


def pytest_collection_finish(session):
    if session.config.option.collectonly or hasattr(session.config, "workerinput"):  # xdist worker
        return
    needed = set()
    for item in session.items:
        needed.update(item.fixturenames)
    # The session's tmp_path_factory (the fixture returns the same object; a hook cannot request it).
    background.start(needed, session.config._tmp_path_factory)


def pytest_sessionfinish(session, exitstatus):
    background.finish()
