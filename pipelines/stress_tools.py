"""Helpers of the stress-suite rules (``/usr/bin/python3 pipelines/stress_tools.py CMD``).

- ``run``: ``arena run`` into a run directory with a wall-clock limit. As tools.py run-engine,
  a numerical failure (exit 2) or a crash leaves a ``run_summary.json`` with status "failed" and
  exits 0 (a failed stress run is a result); a run killed at the limit gets status "failed",
  ``"timeout": true`` and the last time statistics.txt reached. Exit 1 (bad input) fails.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def last_statistics_time(path: Path) -> float | None:
    """Time column of the last row of statistics.txt (the engine flushes each row; while it runs
    the file may still carry its temporary name, statistics.txt.tmp)."""
    if not path.exists():
        path = path.with_name(path.name + ".tmp")
    if not path.exists():
        return None
    rows = [l.split() for l in path.read_text(encoding="utf-8").splitlines()
            if l.strip() and not l.startswith("#")]
    try:
        return float(rows[-1][1]) if rows else None
    except (IndexError, ValueError):
        return None


def cmd_run(args: argparse.Namespace) -> int:
    run_dir = Path(args.out_dir).resolve()
    run_dir.mkdir(parents=True, exist_ok=True)
    for old in list(run_dir.glob("*.hdf5")) + [run_dir / "run_summary.json", run_dir / "statistics.txt"]:
        if old.exists():
            old.unlink()
    cmd = ([] if args.nice is None else ["nice", "-n", str(args.nice)]) + [
        args.arena, "run", args.params, "--threads", str(args.threads), "--quiet",
        "--set", f"Snapshots.output_dir={run_dir}"]
    for s in args.set or []:
        cmd += ["--set", s]
    print("stress run:", " ".join(cmd), flush=True)
    start = time.monotonic()
    # A session of its own, so that a timeout kills the engine and nothing else.
    proc = subprocess.Popen(cmd, start_new_session=True)
    try:
        code = proc.wait(timeout=args.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        reached = last_statistics_time(run_dir / "statistics.txt")
        where = f" at t = {reached:.4g}" if reached is not None else ""
        _write_atomic(run_dir / "run_summary.json", json.dumps({
            "status": "failed", "timeout": True, "time_reached": reached,
            "reason": f"timeout: killed after {args.timeout:g} s wall{where}",
            "threads": args.threads, "snapshots": [], "wall_seconds": time.monotonic() - start,
            "steps": None}, indent=2) + "\n")
        print(f"stress run: timeout after {args.timeout} s", flush=True)
        return 0
    print(f"stress run: exit code {code}", flush=True)
    if code == 1:
        return 1
    summary = run_dir / "run_summary.json"
    if code != 0 and not summary.exists():
        _write_atomic(summary, json.dumps({
            "status": "failed", "reason": f"engine exited with code {code} without a run summary",
            "threads": args.threads, "snapshots": [], "wall_seconds": time.monotonic() - start,
            "steps": None, "time_reached": last_statistics_time(run_dir / "statistics.txt")},
            indent=2) + "\n")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pipelines/stress_tools.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run")
    p.add_argument("--arena", required=True)
    p.add_argument("--params", required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--out-dir", required=True)
    p.add_argument("--timeout", type=float, required=True, help="wall-clock limit in seconds")
    p.add_argument("--nice", type=int, help="run the engine under nice -n NICE")
    p.add_argument("--set", action="append", help="Section.key=value (repeatable)")
    p.set_defaults(func=cmd_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
