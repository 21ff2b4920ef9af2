"""What several pipeline test modules share: the tiny study (configs/tiny.yaml), run once per session.

test_pipeline.py checks its outputs, report and replanning; test_slurm.py runs the same study through
the SLURM profile and compares it with this local run bit for bit. Tests that use it must leave its
directory as they found it (a scheme file edited for a dry run is restored)."""

from __future__ import annotations

import time

import pytest
import yaml
from study_config import private_config, snakemake

TINY_TIMEOUT = 1500  # seconds


@pytest.fixture(scope="session")
def tiny_study(tmp_path_factory) -> dict:
    """The tiny study run once locally (--cores 2) in a private working directory."""
    tmp = tmp_path_factory.mktemp("tiny_study")
    config = private_config(tmp, "tiny")
    start = time.time()
    proc = snakemake(tmp, config, "--cores", "2", timeout=TINY_TIMEOUT)
    elapsed = time.time() - start
    (tmp / "snakemake.out").write_text(proc.stdout + proc.stderr)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-5000:]
    cfg = yaml.safe_load(config.read_text())
    return {"dir": tmp, "config": config, "cfg": cfg, "results": tmp / "results" / cfg["study"],
            "elapsed": elapsed}
