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
    assert failure_lines(ordered) == ["noh/du/wendland-c2: failed check: health check: u negative at t = 0.25",
                                      "blast2/pu/wendland-c2: wrong answer: energy_drift 0.2 > 0.01"]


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
