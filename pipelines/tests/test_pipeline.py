"""End-to-end tests of the Snakemake study pipeline (Snakefile, pipelines/*.smk, configs/).

Run from the repository root:  /usr/bin/python3 -m pytest pipelines/tests -q

- The tiny study (configs/tiny.yaml: N = 8, Sod label 8, du and pu, every test, a small scan)
  runs end to end in a temporary working directory (`snakemake --directory`), using the
  engine binary that exists (engine.build: false: the test never rebuilds the engine) and a
  private copy of configs/schemes/, so that touching a scheme file does not disturb real studies.
- The report is checked against the score records, and loaded in headless Chromium (skipped
  when chromium is not installed: `apt-get install -y chromium`): every <img> must load and the
  screenshot must not be blank.
- `snakemake -n` on configs/full.yaml plans the number of jobs computed here from that config.
- Touching one scheme's parameter file replans only that scheme's jobs.
The tiny study takes a few minutes on 2 cores.
"""

from __future__ import annotations

import html.parser
import json
import math
import os
import re
import shutil
import subprocess
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml
from study_config import ARENA, ROOT, snakemake as _snakemake
from study_config import private_config as _private_config

from toolbox import engine

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = pytest.mark.skipif(not ARENA.exists(), reason="engine binary not built (build/bin/arena)")



def _total_jobs(text: str) -> int:
    m = re.search(r"^total\s+(\d+)", text, re.M)
    return int(m.group(1)) if m else 0


def _planned_jobs(text: str) -> list[tuple[str, dict[str, str]]]:
    """(rule, wildcards) of each job in a `snakemake -n` listing."""
    jobs = []
    for block in re.split(r"\n(?=\[[^\]]+\]\n)", text):
        m = re.search(r"^(?:local)?rule (\w+):", block, re.M)
        if not m:
            continue
        wc = {}
        w = re.search(r"^\s+wildcards: (.*)$", block, re.M)
        if w:
            for item in w.group(1).split(", "):
                key, _, value = item.partition("=")
                wc[key.strip()] = value
        jobs.append((m.group(1), wc))
    return jobs


# --------------------------------------------------------------------------- expected plans
def expected_runs(cfg: dict, schemes: list[str]) -> list[tuple]:
    """(test, scheme, kernel, n, variant) of every run a config asks for."""
    runs = []
    for test, spec in (cfg.get("tests") or {}).items():
        for s in schemes:
            for k in cfg["kernels"]:
                for n in spec["n"]:
                    runs.append((test, s, k, int(n), "base"))
    scans = cfg.get("scan") or []
    for scan in [scans] if isinstance(scans, dict) else scans:
        scan_schemes = schemes if scan.get("schemes") in (None, "available") else scan["schemes"]
        for test in scan.get("tests") or list(cfg["tests"]):
            ns = scan.get("n") or [cfg["tests"][test].get("fiducial")]
            for s in scan_schemes:
                for k in scan.get("kernels") or cfg["kernels"]:
                    for n in ns:
                        for v in scan["values"]:
                            runs.append((test, s, k, int(n), f"{scan['parameter']}={v}"))
    return runs


def expected_job_counts(cfg: dict, schemes: list[str]) -> Counter:
    """Per rule, the jobs a fresh working directory plans (no build rule, stamp written at parse)."""
    runs = expected_runs(cfg, schemes)
    glasses = set()
    shared = (cfg.get("glass") or {}).get("scheme")  # glass.scheme: one glass for every scheme
    for test, s, k, n, _ in runs:
        sizes = [] if test == "evrard" else ([2 * n, n] if test == "sod" else [n])
        glasses |= {(shared or s, k, g) for g in sizes}
    ics = {r[:4] for r in runs}
    base_tk = {(r[0], r[2]) for r in runs if r[4] == "base"}
    # glass.tile: those sizes are tiled from the base glass (rule glass_tile), which is relaxed.
    tile = (cfg.get("glass") or {}).get("tile") or {}
    tiled = {x for x in glasses if x[2] in set(tile.get("sizes") or [])}
    relaxed = (glasses - tiled) | {(s, k, int(tile["base"])) for s, k, _ in tiled}
    counts = Counter(
        grid=len({g for _, _, g in relaxed}), glass=len(relaxed), glass_tile=len(tiled),
        glass_quality=len(glasses),
        ic=len(ics), run=len(runs), score=len(runs),
        evrard_reference=1 if any(r[0] == "evrard" for r in runs) else 0,
        profile_figure=len(base_tk), convergence_figure=len(base_tk),
        glass_figure=len({(k, g) for _, k, g in glasses}), scores_csv=1, report=1, all=1)
    return +counts


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def tiny(tiny_study) -> dict:
    """The tiny study, run once per session (conftest.py; test_slurm.py compares with it)."""
    return tiny_study


def _records(results: Path) -> dict[str, dict]:
    out = {}
    for path in sorted((results / "scores").rglob("*.json")):
        rec = json.loads(path.read_text())
        out[rec["label"]] = rec
    return out


class _Tables(html.parser.HTMLParser):
    """Rows of the report's run tables: {label: {col: text}}, plus every <img> src."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: dict[str, dict[str, str]] = {}
        self.row_class: dict[str, str] = {}
        self.images: list[str] = []
        self._label: str | None = None
        self._col: str | None = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "tr" and "data-label" in a:
            self._label = a["data-label"]
            self.rows[self._label] = {}
            self.row_class[self._label] = a.get("class", "")
        elif tag == "td" and self._label and "data-col" in a:
            self._col, self._text = a["data-col"], ""

    def handle_data(self, data):
        if self._col:
            self._text += data

    def handle_endtag(self, tag):
        if tag == "td" and self._col and self._label:
            self.rows[self._label][self._col] = self._text.strip()
            self._col = None
        elif tag == "tr":
            self._label = None


def _close(text: str, value, rel: float = 1e-5) -> bool:
    if value is None:
        return text == ""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return math.isclose(float(text), float(value), rel_tol=rel, abs_tol=1e-300)
    return text == str(value)


# --------------------------------------------------------------------------- tests
def test_tiny_study_outputs(tiny):
    results = tiny["results"]
    schemes = tiny["cfg"]["schemes"]
    runs = expected_runs(tiny["cfg"], schemes)
    assert (results / "report" / "index.html").stat().st_size > 1000
    pdf = (results / "report" / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and len(pdf) > 10000
    records = _records(results)
    assert len(records) == len(runs)
    lines = (results / "scores.csv").read_text().strip().splitlines()
    assert len(lines) == 1 + len(runs)
    header = lines[0].split(",")
    for col in ("test", "scheme", "kernel", "n", "wall_seconds", "steps", "particle_updates", "status"):
        assert col in header
    assert any(c.startswith("l1_") for c in header)
    print(f"tiny study: {tiny['elapsed']:.0f} s")


def test_report_tables_match_records(tiny):
    results = tiny["results"]
    parser = _Tables()
    parser.feed((results / "report" / "index.html").read_text())
    records = _records(results)
    assert set(parser.rows) == set(records)
    for label, rec in records.items():
        row = parser.rows[label]
        assert row["scheme"] == rec["scheme"] and int(row["n"]) == int(rec["n"])
        for region, value in rec["l1"].items():
            assert _close(row[f"l1_{region}"], value), (label, region, row, value)
        assert _close(row["wall_seconds"], rec.get("wall_seconds")), label
        assert _close(row["steps"], rec.get("steps")), label
        failed = rec.get("status") != "ok"
        assert ("failed" in parser.row_class[label]) == failed
        assert row["status"].startswith("FAILED") == failed
    failed = [label for label, rec in records.items() if rec.get("status") != "ok"]
    expected_failed = [r for r in expected_runs(tiny["cfg"], tiny["cfg"]["schemes"])
                       if r[4].startswith("TimeIntegration.dt_min=")]
    assert len(failed) == len(expected_failed)  # the deliberately failing scan run of tiny.yaml
    for label in failed:
        assert "dt_min" in parser.rows[label]["status"]
    for src in parser.images:
        path = results / "report" / src
        assert path.exists() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", src
    assert len(parser.images) >= 2 * len(tiny["cfg"]["tests"])


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install -y chromium)")
def test_report_in_headless_chromium(tiny, tmp_path):
    report = tiny["results"] / "report"
    page = (report / "index.html").read_text()
    probe = ("<script>window.addEventListener('load',()=>{const i=[...document.images];"
             "document.body.setAttribute('data-images',i.length);"
             "document.body.setAttribute('data-loaded',i.filter(x=>x.complete&&x.naturalWidth>0).length);});"
             "</script></body>")
    check = report / "_chromium_check.html"
    check.write_text(page.replace("</body>", probe))
    base = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run",
            f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000"]
    try:
        dom = subprocess.run(base + ["--dump-dom", check.as_uri()], capture_output=True, text=True,
                             timeout=180).stdout
        shot = tmp_path / "shot.png"
        subprocess.run(base + [f"--screenshot={shot}", "--window-size=1200,2000",
                               (report / "index.html").as_uri()], capture_output=True, timeout=180)
    finally:
        check.unlink()
    images = re.search(r'data-images="(\d+)"', dom)
    loaded = re.search(r'data-loaded="(\d+)"', dom)
    assert images and loaded, dom[:2000]
    assert int(images.group(1)) > 0 and loaded.group(1) == images.group(1)
    import matplotlib.image as mpimg
    import numpy as np

    pixels = mpimg.imread(shot)
    assert pixels.shape[0] > 100 and np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0).shape[0] > 10


def test_second_dry_run_is_empty_and_stamp_stable(tiny):
    stamp = tiny["results"] / "engine.version"
    before = stamp.stat().st_mtime_ns
    proc = _snakemake(tiny["dir"], tiny["config"], "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr
    assert stamp.stat().st_mtime_ns == before
    # A bare touch of a scheme file changes nothing either (Snakemake compares checksums).
    scheme_file = Path(tiny["cfg"]["scheme_dir"]) / "du.yaml"
    old = scheme_file.stat()
    os.utime(scheme_file, (time.time() + 5, time.time() + 5))
    try:
        proc = _snakemake(tiny["dir"], tiny["config"], "-n")
    finally:
        os.utime(scheme_file, ns=(old.st_atime_ns, old.st_mtime_ns))
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_touching_a_scheme_file_replans_only_that_scheme(tiny):
    """Edit (not just touch) pu.yaml: only pu's glasses, ICs, runs, scores (and the report) replan.

    Snakemake 7 records checksums of small input files, so a bare `touch` replans nothing (the
    content is unchanged); an edit (here a comment line) changes mtime and checksum.
    """
    scheme_file = Path(tiny["cfg"]["scheme_dir"]) / "pu.yaml"
    old_text, old = scheme_file.read_text(), scheme_file.stat()
    try:
        scheme_file.write_text(old_text + "# edited by the pipeline test\n")
        proc = _snakemake(tiny["dir"], tiny["config"], "-n", "--rerun-triggers", "mtime")
    finally:
        scheme_file.write_text(old_text)
        os.utime(scheme_file, ns=(old.st_atime_ns, old.st_mtime_ns))
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text[-3000:]
    jobs = _planned_jobs(text)
    assert jobs, text[-3000:]
    schemes = {wc["scheme"] for _, wc in jobs if "scheme" in wc}
    assert schemes == {"pu"}, schemes
    counts = Counter(rule for rule, _ in jobs)
    pu_runs = [r for r in expected_runs(tiny["cfg"], tiny["cfg"]["schemes"]) if r[1] == "pu"]
    assert counts["run"] == len(pu_runs)
    assert counts["score"] == len(pu_runs)
    assert counts["glass"] == len({g for r in pu_runs for g in
                                   ([] if r[0] == "evrard" else [2 * r[3], r[3]] if r[0] == "sod" else [r[3]])})
    assert counts["grid"] == 0 and counts["evrard_reference"] == 0
    # With the original content back, nothing is left to do.
    proc = _snakemake(tiny["dir"], tiny["config"], "-n")
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_full_config_dry_run_plans_expected_jobs(tmp_path):
    config = _private_config(tmp_path, "full")
    cfg = yaml.safe_load(config.read_text())
    proc = _snakemake(tmp_path, config, "-n", "--quiet", "rules")
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    expected = expected_job_counts(cfg, cfg["schemes"])
    text = proc.stdout + proc.stderr
    stats = text.split("Job stats:")[-1]
    planned = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s+\d+\s+\d+\s*$", stats, re.M)
               if m.group(1) != "total"}
    assert planned == dict(expected), (planned, dict(expected))
    assert _total_jobs(text) == sum(expected.values())
    # Sanity: the paper grid of runs.
    assert expected["run"] == 6 * 3 * 3 * 4


def test_default_study_plans_every_available_scheme(tmp_path):
    config = _private_config(tmp_path, "study")
    proc = _snakemake(tmp_path, config, "-n", "--quiet", "rules")
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    listing = subprocess.run([str(ARENA), "list"], capture_output=True, text=True).stdout
    schemes = re.findall(r"^  (\S+)", listing.split("kernels:")[0], re.M)
    cfg = yaml.safe_load(config.read_text())
    expected = expected_job_counts(cfg, schemes)
    assert _total_jobs(proc.stdout + proc.stderr) == sum(expected.values())


def test_build_rule_only_when_the_sources_changed_since_the_build(tmp_path):
    # A copy of the binary and its build record (<binary>.sources, which scripts/build.sh and the
    # build rule write), both under the test's control; the dry runs never build anything. The
    # copy is older than every engine source, as after a `touch` or a checkout of the same content.
    binary = tmp_path / "arena"
    shutil.copy2(ARENA, binary)
    os.utime(binary, (1, 1))
    config = _private_config(tmp_path, "tiny", engine={"build": True, "binary": str(binary), "stamp": "version"})

    def planned_rules():
        proc = _snakemake(tmp_path, config, "-n", "--quiet", "rules")
        assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
        return {rule for rule, _ in _planned_jobs(proc.stdout + proc.stderr)} | set(
            re.findall(r"^(\w+)\s+\d+\s+\d+\s+\d+\s*$", (proc.stdout + proc.stderr).split("Job stats:")[-1], re.M))

    assert "build" in planned_rules()  # no record: what it was built from is unknown
    engine.record_build(binary, engine.sources_digest(ROOT))
    fresh = planned_rules()
    assert "build" not in fresh and "run" in fresh, fresh
    engine.record_build(binary, "0" * 64)  # built from other sources
    assert "build" in planned_rules()
