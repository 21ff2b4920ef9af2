"""Concurrent timed runs get disjoint CPUs (pipelines/core_slots.py, tools.py run-engine)."""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time
from pathlib import Path

import pytest

from pipelines.core_slots import CoreSlots, lock_dir

ROOT = Path(__file__).resolve().parents[2]

CPUS = sorted(os.sched_getaffinity(0))

# Stands in for build/bin/arena: records the CPUs it may run on, then holds them until the other
# run has started too (at most 20 s: on a loaded machine the two runners may start seconds apart)
# and a second more.
FAKE_ARENA = """#!/usr/bin/python3
import glob, json, os, sys, time
out = next(a.split("=", 1)[1] for a in sys.argv if a.startswith("Snapshots.output_dir="))
start = time.time()
open(os.path.join(out, "started"), "w").close()
while len(glob.glob(os.path.join(os.path.dirname(out), "run*", "started"))) < 2 and time.time() < start + 20:
    time.sleep(0.05)
time.sleep(1.0)
with open(os.path.join(out, "affinity.json"), "w") as f:
    json.dump({"cpus": sorted(os.sched_getaffinity(0)), "start": start, "end": time.time()}, f)
with open(os.path.join(out, "run_summary.json"), "w") as f:
    json.dump({"status": "ok"}, f)
"""


@pytest.fixture(autouse=True)
def private_locks(tmp_path, monkeypatch):
    monkeypatch.setenv("ARENA_CORE_LOCKS", str(tmp_path / "locks"))


def test_a_held_cpu_is_not_given_twice():
    with CoreSlots(len(CPUS)) as held:
        assert held == CPUS
        got: list[list[int]] = []

        def take_one() -> None:
            with CoreSlots(1, poll_seconds=0.05) as cpus:
                got.append(list(cpus))

        waiter = threading.Thread(target=take_one)
        waiter.start()
        waiter.join(0.5)
        assert waiter.is_alive() and not got  # every CPU is held: the second request waits
    waiter.join(5)
    assert len(got) == 1 and got[0][0] in CPUS  # and gets one once they are released


def test_another_checkout_does_not_wait_for_this_ones_cpus(tmp_path):
    here, there = tmp_path / "arena", tmp_path / "worktree" / "arena"  # same name, other path
    here.mkdir()
    there.mkdir(parents=True)
    assert lock_dir(here) != lock_dir(there) and lock_dir(here) == lock_dir(here / ".." / "arena")
    assert lock_dir() == lock_dir(ROOT)  # by default, the checkout this module is in
    with CoreSlots(len(CPUS), root=here):
        start = time.monotonic()
        with CoreSlots(len(CPUS), poll_seconds=0.05, root=there) as held:  # at once: other locks
            assert held == CPUS and time.monotonic() - start < 1.0
        got: list[list[int]] = []

        def take_one_here() -> None:
            with CoreSlots(1, poll_seconds=0.05, root=here) as cpus:
                got.append(list(cpus))

        waiter = threading.Thread(target=take_one_here)
        waiter.start()
        waiter.join(0.5)
        assert waiter.is_alive() and not got  # the same checkout still waits for its own runs
    waiter.join(5)
    assert len(got) == 1


def test_more_threads_than_cpus_takes_all_and_says_shared():
    slots = CoreSlots(len(CPUS) + 1)
    with slots as held:
        assert held == CPUS and slots.shared
    with (one := CoreSlots(1)) as held:
        assert len(held) == 1 and not one.shared


@pytest.mark.skipif(len(CPUS) < 2, reason="needs two CPUs to run two runs side by side")
def test_two_concurrent_runs_get_disjoint_cpus(tmp_path):
    arena = tmp_path / "arena"
    arena.write_text(FAKE_ARENA)
    arena.chmod(0o755)
    params = tmp_path / "params.yml"
    params.write_text("{}\n")
    procs = [subprocess.Popen(["/usr/bin/python3", "-m", "pipelines.tools", "run-engine",
                               "--arena", str(arena), "--params", str(params), "--threads", "1",
                               "--out-dir", str(tmp_path / f"run{k}")], stdout=subprocess.PIPE, text=True,
                              cwd=ROOT)
             for k in range(2)]
    logs = [p.communicate(timeout=120)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    seen = [json.loads((tmp_path / f"run{k}" / "affinity.json").read_text()) for k in range(2)]
    assert all(len(s["cpus"]) == 1 for s in seen)
    assert seen[0]["start"] < seen[1]["end"] and seen[1]["start"] < seen[0]["end"]  # they overlapped
    assert seen[0]["cpus"] != seen[1]["cpus"]
    for log, s in zip(logs, seen):
        assert f"on CPUs {s['cpus'][0]}" in log  # the log names the CPUs the engine had
