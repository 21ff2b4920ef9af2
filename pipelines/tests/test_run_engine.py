"""The one engine runner (`python3 -m pipelines.tools run-engine`): failed, crashed and timed-out
runs are results (a run_summary.json with status "failed"), bad input fails, and the engine's own
output goes to the run's log. A small script stands in for build/bin/arena."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

FAKE_ARENA = """#!/usr/bin/python3
import os, sys, time
out = next(a.split("=", 1)[1] for a in sys.argv if a.startswith("Snapshots.output_dir="))
print("[00:00:00] info step 1  t = 0.1  active 8", flush=True)   # a progress line
with open(os.path.join(out, "statistics.txt"), "w") as f:
    f.write("# step time\\n1 0.1\\n2 0.25\\n")
mode = {mode!r}
if mode == "ok":
    open(os.path.join(out, "run_summary.json"), "w").write('{{"status": "ok"}}')
elif mode == "sleep":
    time.sleep(120)
elif mode == "stopped":  # as arena after Ctrl-C or SIGTERM: an interrupted summary, exit 3
    open(os.path.join(out, "run_summary.json"), "w").write('{{"status": "interrupted"}}')
sys.exit({{"ok": 0, "bad-input": 1, "crash": 2, "sleep": 0, "signal": -1, "stopped": 3}}[mode] if mode != "signal" else os.kill(os.getpid(), 9))
"""


@pytest.fixture(autouse=True)
def private_locks(tmp_path, monkeypatch):
    monkeypatch.setenv("ARENA_CORE_LOCKS", str(tmp_path / "locks"))


def _run(tmp_path: Path, mode: str, *extra: str) -> tuple[subprocess.CompletedProcess, Path]:
    arena = tmp_path / "arena"
    arena.write_text(FAKE_ARENA.format(mode=mode))
    arena.chmod(0o755)
    params = tmp_path / "params.yml"
    params.write_text("{}\n")
    run_dir = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "pipelines.tools", "run-engine", "--arena", str(arena),
                           "--params", str(params), "--threads", "1", "--out-dir", str(run_dir), *extra],
                          capture_output=True, text=True, timeout=180, cwd=ROOT)
    return proc, run_dir


def _summary(run_dir: Path) -> dict:
    return json.loads((run_dir / "run_summary.json").read_text())


def test_a_good_run_keeps_its_summary_and_logs_the_engine_output(tmp_path):
    proc, run_dir = _run(tmp_path, "ok")
    assert proc.returncode == 0
    assert _summary(run_dir) == {"status": "ok"}
    assert "info step 1" in proc.stdout and "--quiet" not in proc.stdout
    cpu = json.loads((run_dir / "engine_cpu.json").read_text())
    assert cpu["exit_code"] == 0 and cpu["user_seconds"] >= 0


@pytest.mark.parametrize("mode, code", [("crash", 2), ("signal", -9)])
def test_a_run_that_fails_without_a_summary_gets_one(tmp_path, mode, code):
    proc, run_dir = _run(tmp_path, mode)
    assert proc.returncode == 0  # a failed run is a result
    summary = _summary(run_dir)
    assert summary["status"] == "failed" and f"code {code}" in summary["reason"]
    assert summary["time_reached"] == 0.25  # the last statistics row


def test_a_run_killed_at_the_wall_limit_is_a_timeout(tmp_path):
    proc, run_dir = _run(tmp_path, "sleep", "--timeout", "10", "--nice", "5")  # 10 s: time to start on a loaded machine
    assert proc.returncode == 0
    summary = _summary(run_dir)
    assert summary["status"] == "failed" and summary["timeout"] is True
    assert summary["reason"] == "timeout: killed after 10 s wall at t = 0.25"


@pytest.mark.parametrize("mode, extra, code", [("bad-input", (), 1), ("crash", ("--strict",), 2),
                                               ("sleep", ("--strict", "--timeout", "1"), 1)])
def test_bad_input_and_strict_runs_fail(tmp_path, mode, extra, code):
    """Exit 1 fails the rule (a pipeline or IC bug); --strict (glass runs) fails on any failure."""
    proc, run_dir = _run(tmp_path, mode, *extra)
    assert proc.returncode == code
    assert not (run_dir / "run_summary.json").exists()


def test_a_stopped_run_fails_the_rule(tmp_path):
    """Exit 3 (stopped by Ctrl-C or SIGTERM, restart file written) is no result: the rule fails
    with 3, so Snakemake does not take the run as done."""
    proc, run_dir = _run(tmp_path, "stopped")
    assert proc.returncode == 3
