"""Stress classification (analysis/stress.py) and the matrix (analysis/stress_matrix.py) on
crafted run directories: engine summaries, statistics.txt and snapshots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from analysis.exact.noh import NohSolution
from analysis.snapshot import write_snapshot
from analysis.stress import classify
from analysis.stress_matrix import cell_text, failure_lines, load_stress_records, matrix_table

NOH = {"scene": "noh", "check": {"kind": "noh", "region": [0.25, 0.85], "max_error": 0.75,
                                 "max_energy_drift": 0.02}}
UNIFORM = {"scene": "noisy-glass", "check": {"kind": "uniform", "max_density_scatter": 0.04,
                                             "max_v_rms_over_c_s": 0.1}}
CONSERVE = {"scene": "blast2", "check": {"kind": "conservation", "max_energy_drift": 0.01,
                                         "max_momentum_drift": 0.01}}


def _summary(run: Path, status: str = "ok", **extra) -> dict:
    summary = {"status": status, "reason": "", "snapshots": ["s_0001.hdf5"], "time_end": 0.6,
               "time_reached": 0.6, "wall_seconds": 1.5, "steps": 10, "num_particles": 1000}
    summary.update(extra)
    run.mkdir(parents=True, exist_ok=True)
    (run / "run_summary.json").write_text(json.dumps(summary))
    return summary


def _stats(run: Path, e_tot: list[float], p_x: list[float] | None = None) -> None:
    p_x = p_x or [0.0] * len(e_tot)
    rows = ["# step time dt active E_kin E_therm E_pot E_tot mass p_x p_y p_z"]
    for i, (e, p) in enumerate(zip(e_tot, p_x)):
        rows.append(f"{i} {0.1 * i} 0.1 100 0.5 {e - 0.5} 0 {e} 1 {p} 0 0")
    (run / "statistics.txt").write_text("\n".join(rows) + "\n")


def _noh_snapshot(path: Path, t: float, density_factor: float = 1.0) -> None:
    """Particles on shells around the centre of a 4^3 box with the exact Noh density
    (times density_factor) at time t."""
    rng = np.random.default_rng(0)
    r = rng.uniform(0.01, 0.45, 4000)
    direction = rng.normal(size=(4000, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    sol = NohSolution(time=t)
    rho = sol.evaluate(r) * density_factor
    write_snapshot(path, coordinates=2.0 + r[:, None] * direction,
                   velocities=sol.evaluate(r, "velocity")[:, None] * direction,
                   masses=np.full(4000, 1e-4), densities=rho,
                   pressures=np.maximum(sol.evaluate(r, "pressure"), 1e-8), box_size=(4, 4, 4), time=t)


def test_failed_summary_is_a_failed_check(tmp_path) -> None:
    run = tmp_path / "run"
    reason = "health check: mass not positive for particle 93 at t = 0.0882324"
    summary = _summary(run, "failed", reason=reason, time_reached=0.0882324, snapshots=[])
    _noh_snapshot(run / "noh_failed.hdf5", 0.0882324)
    rec = classify(NOH, summary, run)
    assert rec["outcome"] == "failed check"
    assert rec["time_reached"] == pytest.approx(0.0882324)
    assert rec["explanation"].startswith(reason)
    # the error is measured on the last good state, at its own time
    assert rec["error_time"] == pytest.approx(0.0882324)
    assert rec["error"] == pytest.approx(0.0, abs=1e-9)
    assert cell_text(rec) == "FAILED t=0.0882"


def test_timeout_summary(tmp_path) -> None:
    run = tmp_path / "run"
    summary = _summary(run, "failed", timeout=True, reason="timeout: killed after 900 s wall at t = 0.3",
                       time_reached=0.3, snapshots=[])
    rec = classify(CONSERVE, summary, run)
    assert rec["outcome"] == "timeout" and cell_text(rec) == "TIMEOUT t=0.3"


def test_noh_good_and_bad_snapshots(tmp_path) -> None:
    good, bad = tmp_path / "good", tmp_path / "bad"
    for run, factor in ((good, 1.0), (bad, 0.2)):
        summary = _summary(run)
        _noh_snapshot(run / "s_0001.hdf5", 0.6, factor)
        _stats(run, [1.0, 1.001, 1.002])
        rec = classify(NOH, summary, run)
        if factor == 1.0:
            assert rec["outcome"] == "ran", rec["explanation"]
            assert rec["error"] == pytest.approx(0.0, abs=1e-9)
        else:  # a fifth of the density everywhere: relative L1 0.8 > 0.75
            assert rec["outcome"] == "wrong answer"
            assert rec["error"] == pytest.approx(0.8, rel=1e-9)
            assert rec["explanation"] == "error 0.8 > 0.75"
        assert rec["figures"]["energy_drift"] == pytest.approx(0.002 / 1.0)


def _uniform_snapshot(path: Path, scatter: float, speed: float) -> None:
    rng = np.random.default_rng(1)
    n = 4096
    rho = 1.0 + scatter * rng.standard_normal(n)
    vel = np.zeros((n, 3))
    vel[:, 0] = speed
    write_snapshot(path, coordinates=rng.uniform(0, 1, (n, 3)), velocities=vel,
                   masses=np.full(n, 1 / n), densities=rho, pressures=np.ones(n), time=1.0)


@pytest.mark.parametrize("scatter,speed,outcome", [(0.01, 0.0, "ran"), (0.1, 0.0, "wrong answer"),
                                                   (0.01, 0.5, "wrong answer")])
def test_uniform_scene(tmp_path, scatter, speed, outcome) -> None:
    run = tmp_path / "run"
    summary = _summary(run)
    _uniform_snapshot(run / "s_0001.hdf5", scatter, speed)
    rec = classify(UNIFORM, summary, run)
    assert rec["outcome"] == outcome
    assert rec["figures"]["density_scatter"] == pytest.approx(scatter, rel=0.05)
    c_s = np.sqrt(5 / 3)
    assert rec["figures"]["v_rms_over_c_s"] == pytest.approx(speed / c_s, rel=1e-3)  # c_s from scattered rho


def test_conservation_drift_is_a_wrong_answer(tmp_path) -> None:
    run = tmp_path / "run"
    summary = _summary(run, snapshots=[])
    _stats(run, [2.0, 2.01, 2.1])  # drift 0.1 / (E_kin + E_therm) = 0.05 > 0.01
    rec = classify(CONSERVE, summary, run)
    assert rec["outcome"] == "wrong answer"
    assert rec["figures"]["energy_drift"] == pytest.approx(0.05)
    assert "energy_drift 0.05 > 0.01" in rec["explanation"]
    _stats(run, [2.0, 2.001, 2.002], p_x=[0.0, 0.0, 0.5])  # |dp| / sqrt(2 M E_kin) = 0.5
    rec = classify(CONSERVE, summary, run)
    assert rec["outcome"] == "wrong answer" and "momentum_drift 0.5" in rec["explanation"]


def test_matrix_table_and_failure_lines(tmp_path) -> None:
    recs = [
        {"scene": "noh", "scheme": "pu", "kernel": "wendland-c2", "outcome": "ran", "error": 0.123},
        {"scene": "noh", "scheme": "du", "kernel": "wendland-c2", "outcome": "failed check",
         "time_reached": 0.25, "explanation": "health check: u negative at t = 0.25"},
        {"scene": "blast2", "scheme": "pu", "kernel": "wendland-c2", "outcome": "wrong answer",
         "error": None, "checks": {"energy_drift": {"value": 0.2, "limit": 0.01, "ok": False}},
         "explanation": "energy_drift 0.2 > 0.01"},
    ]
    paths = []
    for i, r in enumerate(recs):
        paths.append(tmp_path / f"{i}.json")
        paths[-1].write_text(json.dumps(r))
    ordered = load_stress_records(paths)
    assert [r["scene"] for r in ordered] == ["noh", "noh", "blast2"]  # SCENE_ORDER
    assert [r["scheme"] for r in ordered][:2] == ["du", "pu"]          # SCHEME_ORDER
    table = matrix_table(ordered)
    assert table["scenes"] == ["noh", "blast2"]
    cells = {(row["scheme"], c["scene"]): c for row in table["rows"] for c in row["cells"] if c}
    assert cells[("du", "noh")]["outcome"] == "failed check" and cells[("du", "noh")]["text"] == "FAILED t=0.25"
    assert cells[("pu", "noh")]["text"] == "ran err 0.123" and cells[("pu", "blast2")]["text"] == "WRONG energy_drift 0.2"
    assert [c for row in table["rows"] if row["scheme"] == "du" for c in row["cells"]][1] is None  # no du blast2
    assert failure_lines(ordered) == [
        "noh/du/wendland-c2: failed check: health check: u negative at t = 0.25 -- not explained",
        "blast2/pu/wendland-c2: wrong answer: energy_drift 0.2 > 0.01 -- not explained"]


def test_record_carries_title_and_limits(tmp_path) -> None:
    from analysis.stress_matrix import scene_lines

    run = tmp_path / "run"
    summary = _summary(run, snapshots=[])
    _stats(run, [2.0, 2.0])
    rec = classify(dict(CONSERVE, title="Two interacting blast waves"), summary, run)
    rec.update(scheme="pu", kernel="wendland-c2")
    assert rec["limits"] == {"max_energy_drift": 0.01, "max_momentum_drift": 0.01}
    assert scene_lines([rec]) == ["blast2: Two interacting blast waves (check conservation; "
                                  "energy_drift <= 0.01, momentum_drift <= 0.01)"]


KNOWN = """\
blast2:
  - schemes: [pu]
    outcome: wrong answer
    mechanism: one-sided fluxes
    published: the same in SWIFT
    see: stress/README.md
noh:
  - schemes: [du, da]
    kernels: [cubic-spline]
    outcome: failed check
    mechanism: 'u negative: a cold pre-shock'
    published: not run
"""


def _records(tmp_path, recs) -> list[Path]:
    paths = []
    for i, r in enumerate(recs):
        paths.append(tmp_path / f"{i}.json")
        paths[-1].write_text(json.dumps(r))
    return paths


def test_known_file_explains_only_its_cells(tmp_path) -> None:
    from analysis.stress_matrix import write_matrix_csv

    known = tmp_path / "known.yaml"
    known.write_text(KNOWN)
    fail = {"outcome": "failed check", "explanation": "health check: u negative at t = 0.25"}
    recs = [dict(fail, scene="noh", scheme="du", kernel="cubic-spline"),
            dict(fail, scene="noh", scheme="du", kernel="wendland-c2"),      # other kernel
            dict(fail, scene="noh", scheme="pu", kernel="cubic-spline"),     # other scheme
            {"scene": "blast2", "scheme": "pu", "kernel": "cubic-spline", "outcome": "wrong answer",
             "explanation": "energy_drift 0.2 > 0.01"},
            {"scene": "blast2", "scheme": "pu", "kernel": "quintic-spline", "outcome": "timeout",
             "explanation": "killed"},                                        # other outcome
            {"scene": "blast2", "scheme": "pu", "kernel": "wendland-c2", "outcome": "ran", "error": 0.1}]
    ordered = load_stress_records(_records(tmp_path, recs), known)
    by = {(r["scene"], r["kernel"], r["scheme"]): r["known"] for r in ordered}
    assert by[("noh", "cubic-spline", "du")] == {"mechanism": "u negative: a cold pre-shock", "published": "not run"}
    assert by[("noh", "wendland-c2", "du")] is None and by[("noh", "cubic-spline", "pu")] is None
    assert by[("blast2", "quintic-spline", "pu")] is None and by[("blast2", "wendland-c2", "pu")] is None
    lines = failure_lines(ordered)
    assert "blast2/pu/cubic-spline: wrong answer: energy_drift 0.2 > 0.01 -- mechanism: one-sided fluxes; " \
           "published scheme: the same in SWIFT (stress/README.md)" in lines
    assert "blast2/pu/quintic-spline: timeout: killed -- not explained" in lines
    assert len(lines) == 5  # the run that ran has no line
    write_matrix_csv(tmp_path / "m.csv", ordered)
    import csv
    rows = {(r["scene"], r["scheme"], r["kernel"]): r["mechanism"] for r in csv.DictReader(open(tmp_path / "m.csv"))}
    assert rows[("noh", "du", "cubic-spline")].startswith("mechanism: u negative")
    assert rows[("noh", "du", "wendland-c2")] == "not explained" and rows[("blast2", "pu", "wendland-c2")] == ""


@pytest.mark.parametrize("text, field", [
    ("noh:\n  - {schemes: [pu], outcome: wrong answer, mechanism: m}", "noh[0].published: missing"),
    ("noh:\n  - {schemes: [pu], outcome: crashed, mechanism: m, published: p}", "noh[0].outcome"),
    ("noh:\n  - {schemes: [pu], outcome: ran, mechanism: m, published: p}", "noh[0].outcome"),
    ("noh:\n  - {schemes: pu, outcome: timeout, mechanism: m, published: p}", "noh[0].schemes: must be a non-empty list"),
    ("noh:\n  - {schemes: [pu], outcome: timeout, mechanism: m, published: p, why: w}", "noh[0].why: unknown field"),
    ("noh:\n  - just text", "noh[0]: must be a mapping"),
    ("noh: {schemes: [pu]}", "noh: must be a list"),
    ("- noh", "must map scene names"),
    ("noh:\n  - {schemes: [pu], outcome: [x: y", "not YAML"),
])
def test_bad_known_file_is_one_line_naming_file_and_field(tmp_path, capsys, text, field) -> None:
    from analysis.__main__ import main

    known = tmp_path / "known.yaml"
    known.write_text(text + "\n")
    paths = _records(tmp_path, [{"scene": "noh", "scheme": "pu", "kernel": "cubic-spline", "outcome": "ran"}])
    code = main(["stress-matrix", "--records", *map(str, paths), "--known", str(known),
                 "--out", str(tmp_path / "matrix")])
    err = capsys.readouterr().err.strip()
    assert code == 1 and not (tmp_path / "matrix.csv").exists()
    assert len(err.splitlines()) == 1 and str(known) in err and field in err


def test_malformed_scene_file_is_one_line(tmp_path, capsys) -> None:
    from analysis.__main__ import main

    scene = tmp_path / "noh.yaml"
    scene.write_text("check: {kind: noh, max_error: [0.75\n")
    run = tmp_path / "run"
    _summary(run, snapshots=[])
    out = tmp_path / "record.json"
    code = main(["stress-classify", "--scene", str(scene), "--summary", str(run / "run_summary.json"),
                 "--scheme", "pu", "--kernel", "cubic-spline", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 1 and not out.exists() and len(err.splitlines()) == 1 and str(scene) in err


def test_repository_known_file_names_real_scenes_schemes_and_kernels() -> None:
    from analysis.stress_known import load_known

    root = Path(__file__).resolve().parents[2]
    known = load_known(root / "stress" / "known.yaml")
    schemes = {p.stem for p in (root / "configs" / "schemes").glob("*.yaml")}
    kernels = {"cubic-spline", "quintic-spline", "wendland-c2"}
    assert known and set(known) <= {p.stem for p in (root / "stress").glob("*.yaml")} - {"known"}
    for entries in known.values():
        for entry in entries:
            assert set(entry["schemes"]) <= schemes and set(entry.get("kernels", [])) <= kernels
