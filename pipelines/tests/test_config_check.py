"""A bad study config fails before any job, with one line naming the key and the allowed values
(pipelines/config_check.py, pipelines/config.schema.yaml)."""

from __future__ import annotations

import json
import resource

import pytest
import yaml
from study_config import ARENA, ROOT, snakemake

from pipelines import config_check
from toolbox import engine

SCHEMES = engine.schemes(ARENA)  # `arena list`, else configs/schemes/*.yaml
KERNELS = ("cubic-spline", "quintic-spline", "wendland-c2")


def _tiny() -> dict:
    return yaml.safe_load((ROOT / "configs" / "tiny.yaml").read_text())


@pytest.mark.parametrize("name", ["study", "tiny", "full", "scan_eta", "stress", "stress_tiny"])
def test_the_repository_configs_are_valid(name):
    cfg = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
    config_check.validate_schema(cfg)
    config_check.check_names(cfg, SCHEMES, KERNELS)


@pytest.mark.parametrize("change, expected", [
    ({"threads": "abc"}, "config threads: 'abc' is not allowed (integer >= 1)"),
    ({"threads": 0}, "config threads: 0 is not allowed (integer >= 1)"),
    ({"thread": 2}, "config: unknown key 'thread' (did you mean threads? known: cost_calibration, engine,"),
    ({"glass": {"mode": "slow"}}, "config glass.mode: 'slow' is not allowed (one of fast, faithful)"),
    ({"tests": {"sedov": {"n": [0]}}}, "config tests.sedov.n.0: 0 is not allowed (integer >= 1)"),
    ({"tests": {"kh": {"n": [8]}}}, "config: unknown key 'kh' under tests (known: ^(sedov|gresho|sod|evrard)$)"),
    ({"engine": {"stamp": "commit"}}, "config engine.stamp: 'commit' is not allowed (one of sources, hash, version)"),
    ({"schemes": "du"}, "config schemes: 'du' is not allowed (\"available\""),
    ({"scan": [{"parameter": "eta", "values": [1]}]}, "config scan.0.parameter: 'eta' is not allowed"),
    ({"score": {"sod_variant": "toro"}}, "config score.sod_variant: 'toro' is not allowed (one of exact, script)"),
])
def test_schema_errors_are_one_line_naming_the_key(change, expected):
    cfg = dict(_tiny(), **change)
    with pytest.raises(config_check.ConfigError) as err:
        config_check.validate_schema(cfg)
    assert str(err.value).startswith(expected), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("change, expected", [
    ({"schemes": ["du", "foo"]}, "config schemes.1: 'foo' is not one of `arena list`: du, da, pu,"),
    ({"kernels": ["cubic"]}, "config kernels.0: 'cubic' is not one of `arena list`: cubic-spline, "
                             "quintic-spline, wendland-c2"),
    ({"glass": {"scheme": "sph"}}, "config glass.scheme: 'sph' is not one of `arena list`"),
    ({"scan": [{"parameter": "SPH.resolution_eta", "values": [1], "schemes": ["gizmo"]}]},
     "config scan.0.schemes.0: 'gizmo' is not one of"),
])
def test_unknown_scheme_or_kernel_names_the_key_and_the_engine_list(change, expected):
    cfg = dict(_tiny(), **change)
    config_check.validate_schema(cfg)  # well-formed: only the engine knows these names
    with pytest.raises(config_check.ConfigError) as err:
        config_check.check_names(cfg, SCHEMES, KERNELS)
    assert str(err.value).startswith(expected), str(err.value)


def test_config_values_get_yaml_types():
    assert config_check.typed({"glass": {"seed": "1", "mode": "fast"}, "n": ["8", "16"], "b": "false",
                               "title": "SPH Arena: tiny"}) == {
        "glass": {"seed": 1, "mode": "fast"}, "n": [8, 16], "b": False, "title": "SPH Arena: tiny"}


@pytest.mark.skipif(not ARENA.exists(), reason="engine binary not built (build/bin/arena)")
@pytest.mark.parametrize("override, key", [
    ("schemes=[foo]", "schemes.0"), ("kernels=[cubic]", "kernels.0"), ("threads=abc", "threads"),
    ("tests={sedov: {n: [x]}}", "tests.sedov.n.0"),
])
def test_snakemake_refuses_a_bad_config_before_any_job(tmp_path, override, key):
    """One line on stderr, exit 1, nothing planned or written, and (in CPU time, which the load
    of a shared machine does not inflate) well under two seconds, Snakemake's start included."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = snakemake(tmp_path, ROOT / "configs" / "tiny.yaml", "-n", "--config", override, timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith(f"config {key}:"), proc.stderr
    assert "job" not in proc.stdout.lower()
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # not even the engine stamp
    assert cpu < 2.0, f"{cpu:.2f} s CPU"


@pytest.mark.skipif(not ARENA.exists(), reason="engine binary not built (build/bin/arena)")
@pytest.mark.parametrize("name", ["tiny", "stress_tiny"])
def test_snakemake_lint_gives_only_the_conda_advice(tmp_path, name):
    """Debian's packages are the environment (pipelines/README.md), so no rule names a conda
    environment; every other lint of Snakemake's is fixed, for the study and the stress rules."""
    proc = snakemake(tmp_path, ROOT / "configs" / f"{name}.yaml", "--lint", "json", timeout=300)
    lints = json.loads(proc.stdout)
    titles = {lint["title"] for kind in lints.values() for item in kind for lint in item["lints"]}
    assert titles == {"Specify a conda environment or container for each rule."}, titles
