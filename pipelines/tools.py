"""Small command-line helpers the Snakemake rules call (``/usr/bin/python3 -m pipelines.tools CMD``,
from the repository root or with it on PYTHONPATH, as the rules set it).

They glue the stages together and keep failure handling out of shell one-liners:

- ``engine-stamp``: write the engine stamp (toolbox/engine.py; only if its text changed).
- ``run-engine``: ``arena run`` into a run directory, on CPUs no concurrent run uses
  (pipelines/core_slots.py), optionally with a wall-clock limit and under ``nice``, recording
  its CPU seconds in ``engine_cpu.json``. The engine's progress lines, one line per snapshot and
  its closing summary go to this command's output (the rule's log). A numerical failure (exit 2),
  a crash or a run killed at the limit still leaves a ``run_summary.json`` (status "failed"; a
  timeout also ``"timeout": true`` and the last time statistics.txt reached) and exits 0, so the
  report can show it; exit 1 (bad input) and, with ``--strict``, any failure fail the command.
  A run stopped by SIGTERM (exit 3, a restart file written) exits 3, and the next run-engine of
  the same inputs continues it with ``--restart`` (pipelines/continuation.py).
- ``final-snapshot``: print the path of a run's last snapshot.
- ``score``: the record of ``analysis score`` for a good run, a "failed" record for a failed one, plus the
  pipeline's fields (label, variant, scan parameter and value, status, reason, threads).
- ``profile`` / ``convergence``: the analysis figures from the runs that succeeded (a placeholder
  figure if none did).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from analysis.__main__ import main as analysis_main
from analysis.snapshot import load_run_summary
from pipelines.continuation import INTERRUPTED, EngineControl, RestartPoint
from pipelines.core_slots import CoreSlots
from toolbox.atomic import write_json
from toolbox.engine import STAMP_MODES, refresh_stamp

ENGINE_CPU_FILE = "engine_cpu.json"  # written by run-engine next to run_summary.json


# ------------------------------------------------------------------------------ engine-stamp
def cmd_engine_stamp(args: argparse.Namespace) -> int:
    _, written = refresh_stamp(args.out, args.arena, args.mode)
    print(f"engine-stamp: {'wrote' if written else 'unchanged'} {args.out}")
    return 0


# ------------------------------------------------------------------------------ run-engine
def last_statistics_time(path: Path) -> float | None:
    """Time column of the last row of statistics.txt (the engine flushes each row; while it runs
    the file may still carry its temporary name, statistics.txt.tmp)."""
    if not path.exists():
        path = path.with_name(path.name + ".tmp")
    if not path.exists():
        return None
    rows = [line.split() for line in path.read_text(encoding="utf-8").splitlines()
            if line.strip() and not line.startswith("#")]
    try:
        return float(rows[-1][1]) if rows else None
    except (IndexError, ValueError):
        return None


def _failed_summary(run_dir: Path, reason: str, threads: int, wall: float, **extra: Any) -> None:
    write_json(run_dir / "run_summary.json", {
        "status": "failed", **extra, "reason": reason, "threads": threads, "snapshots": [],
        "wall_seconds": wall, "steps": None, "particle_updates": None,
        "time_reached": last_statistics_time(run_dir / "statistics.txt")})


def cmd_run_engine(args: argparse.Namespace) -> int:
    """Run the engine with output_dir = the run directory (see the module doc for exit codes)."""
    run_dir = Path(args.out_dir).resolve()
    run_dir.mkdir(parents=True, exist_ok=True)
    point = RestartPoint(run_dir, args.arena, args.params, args.set or [], args.threads)
    resume = point.prepare()  # ["--restart", DIR] when a stopped run of these inputs can continue
    if not resume:
        for old in list(run_dir.glob("*.hdf5")) + [run_dir / "run_summary.json", run_dir / "statistics.txt"]:
            if old.exists() and old.resolve() != Path(args.params).resolve():
                old.unlink()
    cmd = ([] if args.nice is None else ["nice", "-n", str(args.nice)]) + [
        args.arena, "run", args.params, "--threads", str(args.threads),
        "--set", f"Snapshots.output_dir={run_dir}", *(resume or ["--overwrite"])]
    for s in args.set or []:
        cmd += ["--set", s]
    print("run-engine:", " ".join(cmd), flush=True)
    start = time.monotonic()
    control = EngineControl()  # SIGTERM -> the engine; a batch job script's handshake
    with (slots := CoreSlots(args.threads)) as cpus:
        note = " (fewer CPUs than threads: shared)" if slots.shared else ""
        print(f"run-engine: on CPUs {','.join(map(str, cpus))}{note}", flush=True)
        # `nice` execs the engine, so the child is the engine itself: the timeout kills it and
        # nothing else, and a Ctrl-C of the pipeline (its process group) still reaches it.
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        if control.stop_requested():
            print("run-engine: asked to stop before the engine started", flush=True)
            code = INTERRUPTED
        else:
            proc = subprocess.Popen(cmd, preexec_fn=lambda: os.sched_setaffinity(0, cpus))
            with control.running(proc):
                try:
                    code = proc.wait(timeout=args.timeout)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
                    code = None
                except KeyboardInterrupt:
                    # Ctrl-C reached the engine too (same process group): it ends its step,
                    # writes a restart file and exits 3, which is acted on below (the next
                    # run-engine continues it). If it died instead (a second Ctrl-C), so do we.
                    code = proc.wait()
                    if code != INTERRUPTED:
                        raise
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    code = control.finish(code)  # a death by SIGTERM is an interruption (exit 3)
    wall = time.monotonic() - start
    # The engine's CPU seconds (user + system): on a shared, loaded machine its wall time says
    # little, its core-seconds are what the cost model calibrates on (pipelines/cost_model.py).
    # A continued run adds the seconds of its earlier parts.
    cpu = {"user_seconds": 0.0, "system_seconds": 0.0, "segments": 0}
    if resume and (run_dir / ENGINE_CPU_FILE).exists():
        cpu.update({"segments": 1, **json.loads((run_dir / ENGINE_CPU_FILE).read_text(encoding="utf-8"))})
    write_json(run_dir / ENGINE_CPU_FILE, {
        "user_seconds": cpu["user_seconds"] + after.ru_utime - before.ru_utime,
        "system_seconds": cpu["system_seconds"] + after.ru_stime - before.ru_stime,
        "segments": cpu["segments"] + 1,
        "threads": args.threads, "exit_code": code,
        "load_average": list(os.getloadavg())})
    if code == INTERRUPTED:  # not a result: the next run-engine of this run continues it
        point.stopped()
        print(f"run-engine: exit code 3, stopped; a restart file is in {point.restart_dir}", flush=True)
        return INTERRUPTED
    if code in (0, 1, 2, None):  # finished, failed for real, timed out: nothing to continue
        point.discard()  # (a killed run keeps its periodic restart file for the next attempt)
    if code is None:
        print(f"run-engine: timeout after {args.timeout:g} s", flush=True)
        if args.strict:
            return 1
        reached = last_statistics_time(run_dir / "statistics.txt")
        where = f" at t = {reached:.4g}" if reached is not None else ""
        _failed_summary(run_dir, f"timeout: killed after {args.timeout:g} s wall{where}",
                        args.threads, wall, timeout=True)
        return 0
    print(f"run-engine: exit code {code}", flush=True)
    if code == 0:
        return 0
    if code == 1 or args.strict:
        return code if code > 0 else 1
    if not (run_dir / "run_summary.json").exists():  # a crash: record it for the report
        _failed_summary(run_dir, f"engine exited with code {code} without a run summary",
                        args.threads, wall)
    return 0


# ------------------------------------------------------------------------------ final-snapshot
def final_snapshot(summary_path: str | Path) -> Path | None:
    """The last snapshot of a successful run (None if the run failed or wrote none)."""
    summary = load_run_summary(summary_path)
    snaps = summary.get("snapshots") or []
    if summary.get("status") != "ok" or not snaps:
        return None
    path = Path(summary_path).parent / snaps[-1]
    return path if path.exists() else None


def cmd_final_snapshot(args: argparse.Namespace) -> int:
    snap = final_snapshot(args.summary)
    if snap is None:
        print(f"final-snapshot: {args.summary}: the run failed or wrote no snapshot", file=sys.stderr)
        return 1 if args.require else 0
    print(snap)
    return 0


# ------------------------------------------------------------------------------ score
def cmd_score(args: argparse.Namespace) -> int:
    summary = load_run_summary(args.summary)
    snap = final_snapshot(args.summary)
    scan_parameter, scan_value = (args.variant.split("=", 1) if "=" in args.variant else (None, None))
    extra = {"label": args.label, "variant": args.variant, "scan_parameter": scan_parameter,
             "scan_value": scan_value, "reason": summary.get("reason") or "",
             "run_summary": args.summary}
    if snap is not None:
        from analysis.score import build_record
        from analysis.snapshot import load_snapshot

        print(f"score: {args.label} from {snap}", flush=True)
        record = build_record(args.test, load_snapshot(snap), summary, args.reference, args.n,
                              args.sod_variant, args.gresho_radius)
        record["summary"] = args.summary
        record.setdefault("status", "ok")
    else:
        record = {
            "test": args.test, "scheme": summary.get("scheme") or args.scheme,
            "kernel": summary.get("kernel") or args.kernel, "n": args.n, "l1": {},
            "wall_seconds": summary.get("wall_seconds"), "steps": summary.get("steps"),
            "particle_updates": summary.get("particle_updates"),
            "num_particles": summary.get("num_particles"), "threads": summary.get("threads"),
            "time": summary.get("time_reached"), "status": "failed",
        }
        if summary.get("status") == "ok":
            extra["reason"] = "no final snapshot"
        print(f"score: {args.label} failed: {extra['reason']}")
    record.update(extra)
    # The engine id (the wildcard): the snapshot's /HydroScheme "Scheme" is the long description.
    if record.get("scheme") and record["scheme"] != args.scheme:
        record["scheme_description"] = record["scheme"]
    record["scheme"] = args.scheme
    record["kernel"] = args.kernel
    write_json(args.out, record, indent=1)
    return 0


# ------------------------------------------------------------------------------ figures
def placeholder_figure(prefix: str, text: str) -> None:
    """PREFIX.png and PREFIX.pdf with a line of text (when there is nothing to plot)."""
    from analysis.plots import style
    import matplotlib.pyplot as plt

    style.apply_style()
    fig, ax = plt.subplots(figsize=(style.COLUMN_WIDTH, 1.2))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    style.save(fig, prefix)


def _display_name(scheme: str) -> str:
    from analysis.plots import style

    return style.scheme_label(scheme)


def cmd_profile(args: argparse.Namespace) -> int:
    snaps, labels, failed = [], [], []
    for path in args.summaries:
        snap = final_snapshot(path)
        scheme = load_run_summary(path).get("scheme") or Path(path).parents[3].name
        if args.schemes and len(args.schemes) == len(args.summaries):
            scheme = args.schemes[args.summaries.index(path)]
        if snap is None:
            failed.append(scheme)
        else:
            snaps.append(str(snap))
            labels.append(_display_name(scheme))
    if not snaps:
        placeholder_figure(args.out, f"{args.test}: every run failed ({', '.join(failed)})")
        return 0
    argv = ["plot-profile", "--test", args.test, "--snapshots", *snaps,
           "--labels", *labels, "--out", args.out, "--sod-variant", args.sod_variant, "--gresho-radius", args.gresho_radius]
    if args.reference:
        argv += ["--reference", args.reference]
    print("profile:", " ".join(argv), "(failed: %s)" % (", ".join(failed) or "none"), flush=True)
    return analysis_main(argv)


def cmd_convergence(args: argparse.Namespace) -> int:
    good = []
    for path in args.records:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
        if record.get("status") == "ok" and any(v is not None for v in (record.get("l1") or {}).values()):
            good.append(path)
    if not good:
        placeholder_figure(args.out, f"{args.test}: no successful run to plot")
        return 0
    argv = ["plot-convergence", "--scores", *good, "--test", args.test,
           "--kernel", args.kernel, "--out", args.out]
    if args.fiducial:
        argv += ["--fiducial", str(args.fiducial)]
    if args.muted:
        argv += ["--muted", *args.muted]
    print("convergence:", " ".join(argv), flush=True)
    return analysis_main(argv)


# ------------------------------------------------------------------------------ CLI
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python3 -m pipelines.tools", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("engine-stamp")
    p.add_argument("--arena", required=True)
    p.add_argument("--mode", choices=STAMP_MODES, default="sources")
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_engine_stamp)

    p = sub.add_parser("run-engine")
    p.add_argument("--arena", required=True)
    p.add_argument("--params", required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--out-dir", required=True)
    p.add_argument("--set", action="append", help="Section.key=value (repeatable)")
    p.add_argument("--strict", action="store_true", help="any failure fails (glass runs)")
    p.add_argument("--timeout", type=float, help="wall-clock limit in seconds (stress runs)")
    p.add_argument("--nice", type=int, help="run the engine under nice -n NICE")
    p.set_defaults(func=cmd_run_engine)

    p = sub.add_parser("final-snapshot")
    p.add_argument("--summary", required=True)
    p.add_argument("--run-dir")
    p.add_argument("--require", action="store_true")
    p.set_defaults(func=cmd_final_snapshot)

    p = sub.add_parser("score")
    p.add_argument("--test", required=True)
    p.add_argument("--summary", required=True)
    p.add_argument("--reference")
    p.add_argument("--n", type=int, required=True)
    p.add_argument("--scheme", required=True)
    p.add_argument("--kernel", required=True)
    p.add_argument("--variant", required=True)
    p.add_argument("--label", required=True)
    p.add_argument("--sod-variant", default="exact")
    p.add_argument("--gresho-radius", default="cylindrical")
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_score)

    p = sub.add_parser("profile")
    p.add_argument("--test", required=True)
    p.add_argument("--summaries", nargs="+", required=True)
    p.add_argument("--schemes", nargs="*", help="scheme id of each summary (panel labels)")
    p.add_argument("--reference")
    p.add_argument("--sod-variant", default="exact")
    p.add_argument("--gresho-radius", default="cylindrical")
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_profile)

    p = sub.add_parser("convergence")
    p.add_argument("--test", required=True)
    p.add_argument("--kernel", required=True)
    p.add_argument("--records", nargs="+", required=True)
    p.add_argument("--fiducial", type=int)
    p.add_argument("--muted", nargs="*", default=[])
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_convergence)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
