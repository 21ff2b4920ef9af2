"""Tests of analysis/report.py (the study report) on synthetic score records; no engine needed."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from analysis import report


def _record(test, scheme, n, l1, wall, steps=100, status="ok", variant="base", kernel="wendland-c2",
            reason=""):
    rec = {"test": test, "scheme": scheme, "kernel": kernel, "n": n, "l1": l1, "wall_seconds": wall,
           "steps": steps, "particle_updates": steps * n**3, "num_particles": n**3, "threads": 2,
           "status": status, "variant": variant, "reason": reason}
    if variant != "base":
        rec["scan_parameter"], rec["scan_value"] = variant.split("=", 1)
    return rec


def _png(path: Path) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [1, 0])
    fig.savefig(path, dpi=50)
    plt.close(fig)
    return str(path)


@pytest.fixture()
def records(tmp_path):
    # Sedov: A: L1 = 1.0 t^-1, B: L1 = 0.3 t^-0.5, two labels each; B fails at n = 32.
    recs = [
        _record("sedov", "du", 16, {"shell": 0.1}, 10.0),
        _record("sedov", "du", 32, {"shell": 0.01}, 100.0),
        _record("sedov", "pu", 16, {"shell": 0.3 / math.sqrt(5.0)}, 5.0),
        _record("sedov", "pu", 32, {"shell": 0.3 / math.sqrt(50.0)}, 50.0),
        _record("sedov", "gizmo-mfm", 16, {"shell": 0.05}, 40.0),
        _record("sedov", "gizmo-mfm", 32, {}, 90.0, status="failed", reason="dt below dt_min"),
        _record("sod", "du", 8, {"rarefaction": 0.01, "contact": 0.02, "shock": 0.03, "tube": 0.015}, 3.0),
        _record("sod", "pu", 8, {"rarefaction": 0.011, "contact": 0.01, "shock": 0.031, "tube": 0.012}, 3.5),
        _record("sedov", "pu", 16, {"shell": 0.05}, 6.0, variant="SPH.resolution_eta=1.3"),
        _record("sedov", "pu", 16, {"shell": 0.06}, 4.0, variant="SPH.resolution_eta=1.2"),
    ]
    paths = []
    for i, rec in enumerate(recs):
        p = tmp_path / f"rec{i}.json"
        p.write_text(json.dumps(rec))
        paths.append(str(p))
    return paths


def test_loglog_fit_recovers_power_law():
    slope, intercept = report.loglog_fit([1, 10, 100], [2.0, 0.2, 0.02])
    assert slope == pytest.approx(-1.0) and intercept == pytest.approx(math.log10(2.0))
    assert report.loglog_fit([5, 5], [1, 2]) is None


def test_summary_names_lowest_error_and_equal_runtime_winner(records):
    recs = report.load_records(records)
    lines = report.summarise_test(recs, "sedov", 32)
    fid = next(l for l in lines if "fiducial" in l)
    # at n = 32: du 0.01 < pu 0.0424; gizmo-mfm failed
    assert "lowest" in fid and ": du (0.01)" in fid
    eq = next(l for l in lines if "equal runtime" in l)
    # t* = sqrt(100 * 50) = 70.7 s; du: 1/70.7 = 0.0141, pu: 0.3/sqrt(70.7) = 0.0357 -> du
    assert "lowest du" in eq and "t* = 70.7 s" in eq
    assert any("FAILED" in l and "gizmo-mfm" in l and "dt below dt_min" in l for l in lines)
    # Where pu wins at equal runtime: a much later time (B decays more slowly, so here du still wins).
    fits = report.runtime_fits([r for r in recs if r["variant"] == "base" and r["test"] == "sedov"], "shell")
    assert fits["du"][0] == pytest.approx(-1.0) and fits["pu"][0] == pytest.approx(-0.5)
    assert "gizmo-mfm" not in fits  # one successful point: no fit


def test_scores_csv_one_row_per_run(records, tmp_path):
    recs = report.load_records(records)
    out = tmp_path / "scores.csv"
    report.write_scores_csv(out, recs)
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == len(recs)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["l1_shell"] == "" and failed[0]["reason"] == "dt below dt_min"
    sod = [r for r in rows if r["test"] == "sod" and r["scheme"] == "pu"][0]
    assert float(sod["l1_contact"]) == 0.01 and float(sod["wall_seconds"]) == 3.5
    scan = [r for r in rows if r["variant"] != "base"]
    assert {r["scan_value"] for r in scan} == {"1.2", "1.3"}
    assert all(r["label"].endswith(r["variant"]) for r in scan)
    # The analysis loaders accept this CSV (wide l1_<region> columns).
    from analysis.records import load_rows

    assert any(r.region == "contact" for r in load_rows([out]))


def test_build_report_html_pdf(records, tmp_path):
    figs = tmp_path / "figs"
    figs.mkdir()
    figures = [_png(figs / f"{kind}_{t}_wendland-c2.png") for kind in ("profile", "convergence")
               for t in ("sedov", "sod")] + [_png(figs / "glass_energy_wendland-c2_n16.png")]
    cfg = tmp_path / "study.yaml"
    cfg.write_text("study: synthetic\n")
    stamp = tmp_path / "engine.version"
    stamp.write_text("arena 0.1.0 (commit abc)\n")
    recs = report.load_records(records)
    out = report.build_report("synthetic", "Synthetic", recs, figures, tmp_path / "report",
                              {"sedov": 32, "sod": 8}, configs=[str(cfg)], engine_stamp=str(stamp),
                              repo=str(tmp_path), scores_csv=str(tmp_path / "scores.csv"))
    page = out["html"].read_text()
    assert out["pdf"].read_bytes().startswith(b"%PDF")
    assert (tmp_path / "scores.csv").exists()
    for f in figures:
        assert f'src="img/{Path(f).name}"' in page
        assert (tmp_path / "report" / "img" / Path(f).name).exists()
    assert 'id="runs-sedov"' in page and 'id="runs-sod"' in page
    assert 'data-label="sedov/gizmo-mfm/wendland-c2/n32"' in page
    assert 'class="failed"' in page and "FAILED: dt below dt_min" in page
    assert '<td data-col="l1_contact">0.01</td>' in page
    assert "scan_SPH.resolution_eta_sedov.png" in page
    assert (tmp_path / "report" / "img" / "scan_SPH.resolution_eta_sedov.png").exists()
    assert "arena 0.1.0 (commit abc)" in page and "study: synthetic" in page
    assert "logical CPUs" in page
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert set(summary["summaries"]) == {"sedov", "sod"}


def test_report_with_every_run_failed(tmp_path):
    p = tmp_path / "r.json"
    p.write_text(json.dumps(_record("gresho", "du", 8, {}, None, status="failed", reason="crash")))
    out = report.build_report("s", "S", report.load_records([p]), [], tmp_path / "rep", {"gresho": 8},
                              repo=str(tmp_path))
    page = out["html"].read_text()
    assert "no successful run at the fiducial" in page and "FAILED: crash" in page
