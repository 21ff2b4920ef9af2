"""End-to-end test of the stress-suite stage (pipelines/stress.smk, configs/stress_tiny.yaml).

The tiny stress study (du and pu, wendland-c2, three small scenes from pipelines/tests/stress_scenes,
one of which fails on purpose) runs in a temporary directory in well under a minute; the report's
stress matrix must match the classification records cell by cell. Dry runs check that the default
study plans no stress job and configs/stress.yaml plans the whole 6 x 3 x 8 matrix.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
from pathlib import Path

import background
import pytest
from study_config import ARENA, ROOT, private_config, snakemake as _snakemake, snakemake_cmd


def _config(tmp: Path, name: str) -> Path:
    return private_config(tmp, name, engine={"build": False, "binary": str(ARENA), "stamp": "version"})


@background.early("stress_tiny", rank=1)
def _stress_tiny(tmp_path_factory):
    """The tiny stress study, started beside the other tests (background.py)."""
    work = tmp_path_factory.mktemp("stress_tiny")
    config = _config(work, "stress_tiny")
    # The timeout is a safety net: the studies run side by side and share the CPUs.
    proc = background.run(snakemake_cmd(work, config, "--cores", "1"), timeout=1800, cwd=work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = work / "results" / "stress_tiny"
    records = {}
    for path in (out / "stress" / "records").rglob("*.json"):
        rec = json.loads(path.read_text())
        records[(rec["scene"], rec["scheme"], rec["kernel"])] = rec
    return out, records


@pytest.fixture(scope="session")
def stress_tiny(tmp_path_factory):
    return background.result("stress_tiny", tmp_path_factory)


def test_records_classify_each_run(stress_tiny):
    _, records = stress_tiny
    assert set(records) == {(s, sc, "wendland-c2") for s in ("noh-small", "sod-hard-small", "sedov-fail")
                            for sc in ("du", "pu")}
    for scheme in ("du", "pu"):
        failed = records[("sedov-fail", scheme, "wendland-c2")]
        assert failed["outcome"] == "failed check"
        assert failed["time_reached"] == 0
        assert "dt_min" in failed["explanation"] and "\n" not in failed["explanation"]
        tube = records[("sod-hard-small", scheme, "wendland-c2")]
        # the scene's limit (1e-4) is below any real error: a wrong answer with the measured error
        assert tube["outcome"] == "wrong answer" and tube["error"] > 1e-4
        assert tube["explanation"].startswith("error ")
        noh = records[("noh-small", scheme, "wendland-c2")]
        assert noh["outcome"] in ("ran", "wrong answer") and 0 < noh["error"] < 10
        assert noh["figures"]["energy_drift"] < 0.02


def test_report_matrix_matches_records(stress_tiny):
    out, records = stress_tiny
    page = (out / "report" / "index.html").read_text()
    assert '<h2 id="stress">' in page and (out / "report" / "img" / "stress_matrix.png").stat().st_size > 1000
    cells = re.findall(r'data-scheme="([^"]+)" data-kernel="([^"]+)" data-scene="([^"]+)" '
                       r'data-outcome="([^"]+)"[^>]*>([^<]*)<', page)
    assert len(cells) == len(records)
    from analysis.stress_matrix import cell_text

    for scheme, kernel, scene, outcome, text in cells:
        rec = records[(scene, scheme, kernel)]
        assert outcome == rec["outcome"]
        assert text.replace("&#x27;", "'") == cell_text(rec)
    for rec in records.values():  # every failure explained in one line
        if rec["outcome"] != "ran":
            assert f"{rec['scene']}/{rec['scheme']}/{rec['kernel']}: {rec['outcome']}" in page
    # stress_scenes/known.yaml explains du's sedov-fail beside its cell; pu's says it has none
    lines = re.findall(r"<li>(sedov-fail/\w+/wendland-c2: failed check: [^<]*)</li>", page)
    assert len(lines) == 2 and lines[0].startswith("sedov-fail/du/")
    assert "-- mechanism: dt_min 1e-3 is above the hot particles" in lines[0]
    assert lines[1].endswith("-- not explained")
    with open(out / "stress" / "matrix.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert {(r["scene"], r["scheme"], r["kernel"]): r["outcome"] for r in rows} == {
        k: v["outcome"] for k, v in records.items()}
    mechanism = {(r["scene"], r["scheme"]): r["mechanism"] for r in rows}
    assert mechanism[("sedov-fail", "du")].startswith("mechanism: dt_min") and mechanism[("noh-small", "du")] in (
        "", "not explained")  # ran, or a wrong answer nobody explained


def test_default_study_plans_no_stress_and_stress_config_plans_the_matrix(tmp_path):
    default = _snakemake(tmp_path, ROOT / "configs" / "study.yaml", "-n", "--config",
                         f"engine={{build: false, binary: {ARENA}}}", timeout=300)
    assert default.returncode == 0, default.stderr[-2000:]
    assert "stress_run" not in default.stdout
    full = _snakemake(tmp_path, _config(tmp_path, "stress"), "-n", timeout=300)
    assert full.returncode == 0, full.stderr[-2000:]
    counts = dict(re.findall(r"^(stress_\w+)\s+(\d+)", full.stdout, re.M))
    schemes = len(re.findall(r"^  (\S+)  ", subprocess.run([str(ARENA), "list"], capture_output=True,
                                                           text=True).stdout.split("kernels:")[0], re.M))
    assert int(counts["stress_run"]) == schemes * 3 * 8
    assert int(counts["stress_classify"]) == schemes * 3 * 8
