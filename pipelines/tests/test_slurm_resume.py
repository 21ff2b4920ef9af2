"""The pieces of profiles/slurm that need no scheduler.

- The engine runner's continuation (pipelines/continuation.py, `tools.py run-engine`): a SIGTERM to
  the runner reaches the engine, which writes a restart file; the runner exits 3; the next
  run-engine of the same inputs continues with --restart and ends bit-identical to an
  uninterrupted run. Changed inputs never continue a stale restart file; exit 2 is not continued.
- The job-script handshake (ARENA_ENGINE_CONTROL): engine.pid while the engine runs, exit_code after,
  and a `terminate` flag that stops a run before it starts.
- submit.py's sbatch request from a job's properties and the site settings; status.py's states.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ARENA = ROOT / "build" / "bin" / "arena"
PY = "/usr/bin/python3"
ENV = dict(os.environ, PYTHONPATH=str(ROOT))


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


submit = _load("slurm_submit", ROOT / "profiles" / "slurm" / "submit.py")
status = _load("slurm_status", ROOT / "profiles" / "slurm" / "status.py")
needs_engine = pytest.mark.skipif(not ARENA.exists(), reason="engine binary not built (build/bin/arena)")


@pytest.fixture(scope="module")
def sedov(tmp_path_factory) -> Path:
    """A Sedov N = 8 IC on a lattice, with small steps (a run of a few seconds)."""
    d = tmp_path_factory.mktemp("sedov")
    subprocess.run([PY, "-m", "ics", "grid", "--n", "8", "--out-ic", str(d / "grid.hdf5")], env=ENV, check=True,
                   capture_output=True)
    subprocess.run([PY, "-m", "ics", "sedov", "--glass", str(d / "grid.hdf5"), "--n", "8", "--scheme", "du",
                    "--kernel", "wendland-c2", "--out-ic", str(d / "ic.hdf5"), "--out-params", str(d / "params.yml")],
                   env=ENV, check=True, capture_output=True)
    return d


def _runner(sedov: Path, out: Path, *extra: str, env=None) -> subprocess.Popen:
    cmd = [PY, "-m", "pipelines.tools", "run-engine", "--arena", str(ARENA), "--params", str(sedov / "params.yml"),
           "--threads", "1", "--out-dir", str(out), "--set", "TimeIntegration.dt_max=5e-5", *extra]
    return subprocess.Popen(cmd, env=env or ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _wait_for(path: Path, seconds: float = 120) -> None:
    end = time.time() + seconds
    while not path.exists():
        assert time.time() < end, f"{path} did not appear"
        time.sleep(0.05)


@needs_engine
def test_sigterm_to_the_runner_stops_and_the_next_run_continues_bit_identical(sedov, tmp_path):
    reference = tmp_path / "reference"
    proc = _runner(sedov, reference)
    assert proc.wait(timeout=600) == 0, proc.stdout.read()
    split = tmp_path / "split"
    proc = _runner(sedov, split)
    _wait_for(split / "sedov_0000.hdf5")  # the engine is stepping
    proc.send_signal(signal.SIGTERM)
    out = proc.communicate(timeout=600)[0]
    assert proc.returncode == 3, out
    assert (split / "restart" / "restart.bin").exists()
    proc = _runner(sedov, split)
    out = proc.communicate(timeout=600)[0]
    assert proc.returncode == 0 and "--restart" in out, out
    a = json.loads((reference / "run_summary.json").read_text())
    b = json.loads((split / "run_summary.json").read_text())
    assert a["steps"] == b["steps"] and a["snapshots"] == b["snapshots"] and b["status"] == "ok"
    assert (reference / "statistics.txt").read_bytes() == (split / "statistics.txt").read_bytes()
    import h5py
    import numpy as np
    with h5py.File(reference / a["snapshots"][-1]) as fa, h5py.File(split / b["snapshots"][-1]) as fb:
        for name in fa["PartType0"]:
            assert np.asarray(fa["PartType0"][name]).tobytes() == np.asarray(fb["PartType0"][name]).tobytes(), name
    assert not (split / "restart").exists()


@needs_engine
def test_changed_inputs_or_a_real_failure_start_afresh(sedov, tmp_path):
    out = tmp_path / "run"
    proc = _runner(sedov, out)
    _wait_for(out / "sedov_0000.hdf5")
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=600) == 3
    # Another override is another run: the restart file is not used (and is replaced).
    proc = _runner(sedov, out, "--set", "SPH.viscosity_alpha=0.8")
    text = proc.communicate(timeout=600)[0]
    assert proc.returncode == 0 and "--restart" not in text, text
    # Exit 2 (a hot particle needs dt < dt_min at t = 0) is a result, and leaves nothing to continue.
    proc = _runner(sedov, out, "--set", "TimeIntegration.dt_max=0.01", "--set", "TimeIntegration.dt_min=0.009")
    text = proc.communicate(timeout=600)[0]
    assert proc.returncode == 0 and "exit code 2" in text, text
    assert json.loads((out / "run_summary.json").read_text())["status"] == "failed"
    assert not (out / "restart").exists()


@needs_engine
def test_job_script_handshake(sedov, tmp_path):
    control = tmp_path / "control"
    control.mkdir()
    env = dict(ENV, ARENA_ENGINE_CONTROL=str(control))
    out = tmp_path / "run"
    proc = _runner(sedov, out, env=env)
    _wait_for(out / "sedov_0000.hdf5")
    pid = int((control / "engine.pid").read_text())
    os.kill(pid, signal.SIGTERM)  # what jobscript.sh does with the scheduler's TERM
    assert proc.wait(timeout=600) == 3
    assert (control / "exit_code").read_text().strip() == "3" and not (control / "engine.pid").exists()
    (control / "exit_code").unlink()
    (control / "terminate").touch()  # the TERM came before the engine started
    proc = _runner(sedov, out, env=env)
    text = proc.communicate(timeout=600)[0]
    assert proc.returncode == 3 and "before the engine started" in text, text
    assert (control / "exit_code").read_text().strip() == "3"


def test_sbatch_request_from_rule_resources(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    props = {"type": "single", "rule": "run", "threads": 4, "jobid": 7,
             "wildcards": {"test": "sedov", "scheme": "du", "kernel": "wendland-c2", "n": "64",
                           "variant": "SPH.resolution_eta=1.3"},
             "resources": {"mem_mb": 12000, "runtime": 3000}}
    settings = {"partition": "compute", "account": "proj42", "qos": None, "node_cpus": None,
                "node_mem_mb": None, "max_time_minutes": None, "signal_seconds": 300,
                "log_dir": "logs/slurm", "sbatch_extra": ["--constraint=avx2"]}
    limits = lambda part: {"cpus": 64, "mem_mb": 256000, "minutes": submit.slurm_minutes("1-00:00:00")}
    cmd = submit.sbatch_command(props, settings, limits_of=limits)
    assert "--cpus-per-task=4" in cmd and "--mem=12000M" in cmd and "--time=1440" in cmd
    assert "--signal=B:TERM@300" in cmd and "--requeue" in cmd and "--partition=compute" in cmd
    assert "--account=proj42" in cmd and not any(c.startswith("--qos") for c in cmd)
    assert cmd[-1] == "--constraint=avx2"
    log = next(c for c in cmd if c.startswith("--output="))
    assert log.endswith("logs/slurm/run/sedov.du.wendland-c2.64.SPH.resolution_eta_1.3.%j.log")
    with pytest.raises(submit.SubmitError, match="threads = 128 but a node has 64"):
        submit.sbatch_command(dict(props, threads=128), settings, limits_of=limits)
    short = submit.sbatch_command(dict(props, resources={"runtime": 1}), dict(settings, max_time_minutes=30),
                                  limits_of=limits)
    assert "--time=1" in short and "--signal=B:TERM@30" in short and "--mem=1000M" in short
    assert [submit.slurm_minutes(t) for t in ("infinite", "30", "1:00", "2:30:00", "2-12", "0:30")] == \
        [None, 30, 1, 150, 3600, 1]


def test_status_states():
    assert status.classify("COMPLETED", False) == "success"
    for s in ("PENDING", "RUNNING", "COMPLETING", "REQUEUED", "SUSPENDED"):
        assert status.classify(s, True) == "running"
    for s in ("FAILED", "TIMEOUT", "CANCELLED+", "NODE_FAIL", "OUT_OF_MEMORY", "DEADLINE"):
        assert status.classify(s, True) == "failed"
    assert status.classify("PREEMPTED", True) == "running" and status.classify("PREEMPTED", False) == "failed"


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
