"""The ``score`` sub-command: one JSON record per run (docs/formats.md, docs/physics.md 5).

Record keys: test, scheme, kernel, n, l1 {region: value}, wall_seconds, steps,
particle_updates, time; plus num_particles, status, regions {region: {lo, hi,
n_particles}}, options, snapshot and summary paths.  Scheme and kernel come from the
snapshot's /HydroScheme attributes, falling back to run_summary.json.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from analysis import __version__
from analysis.exact.evrard import read_reference
from analysis.norms import TESTS, compare, region_norms
from analysis.snapshot import Snapshot, load_run_summary, load_snapshot
from toolbox.atomic import write_json
from toolbox.cli import positive_int


def resolution_label(test: str, num_particles: int) -> int:
    """The resolution label n of a run from its particle count.

    Sedov/Gresho/Evrard: N = n^3.  Sod (label = right glass N^3, left (2N)^3, each
    tiled twice, docs/physics.md 5.5): N = 2 (2n)^3 + 2 n^3 = 18 n^3.
    """
    per = 18.0 if test == "sod" else 1.0
    return int(round((num_particles / per) ** (1.0 / 3.0)))


def build_record(
    test: str,
    snapshot: Snapshot,
    summary: dict[str, Any],
    reference_path: str | None = None,
    n: int | None = None,
    sod_variant: str = "exact",
    gresho_radius: str = "cylindrical",
) -> dict[str, Any]:
    """Score ``snapshot`` and assemble the record (see the module docstring)."""
    reference = read_reference(reference_path) if reference_path else None
    if reference is not None and "time" in reference.metadata:
        t_ref = float(reference.metadata["time"])
        if abs(t_ref - snapshot.time) > 1e-6 * max(1.0, t_ref):
            print(
                f"score: warning: reference time {t_ref} != snapshot time {snapshot.time}",
                file=sys.stderr,
            )
    comparison = compare(test, snapshot, reference, sod_variant, gresho_radius)  # type: ignore[arg-type]
    norms = region_norms(comparison)
    options: dict[str, Any] = {"quantity": comparison.quantity}
    if test == "sod":
        options["sod_variant"] = sod_variant
    if test == "gresho":
        options["gresho_radius"] = gresho_radius
    if reference is not None:
        options["reference"] = reference_path
        options["reference_generator"] = reference.metadata.get("generator")
        options["reference_n_shells"] = reference.metadata.get("n_shells")
    return {
        "test": test,
        "scheme": snapshot.scheme or summary.get("scheme"),
        "kernel": snapshot.kernel or summary.get("kernel"),
        "n": n if n is not None else resolution_label(test, snapshot.n_particles),
        "l1": {name: rn.l1 for name, rn in norms.items()},
        "wall_seconds": summary.get("wall_seconds"),
        "steps": summary.get("steps"),
        "particle_updates": summary.get("particle_updates"),
        "time": snapshot.time,
        "num_particles": snapshot.n_particles,
        "threads": summary.get("threads"),
        "status": summary.get("status"),
        "regions": {
            name: {"lo": rn.region.lo, "hi": rn.region.hi, "n_particles": rn.n_particles}
            for name, rn in norms.items()
        },
        "options": options,
        "snapshot": snapshot.path,
        "analysis_version": __version__,
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the score sub-command."""
    parser.add_argument("--test", required=True, choices=TESTS)
    parser.add_argument("--snapshot", required=True, help="final snapshot (HDF5)")
    parser.add_argument("--summary", help="run_summary.json of the run")
    parser.add_argument("--reference", help="Evrard reference file (required for evrard)")
    parser.add_argument("--n", type=positive_int, help="resolution label (default: from particle count)")
    parser.add_argument("--sod-variant", choices=("exact", "script"), default="exact",
                        help="Sod solution: exact Toro (default) or the paper script's")
    parser.add_argument("--gresho-radius", choices=("cylindrical", "spherical"),
                        default="cylindrical", help="Gresho radius (spherical = paper script)")
    parser.add_argument("--out", required=True, help="output JSON record")


def run_cli(args: argparse.Namespace) -> int:
    """Score one run and write its record; exit code 1 on bad input."""
    if args.test == "evrard" and not args.reference:
        print("score: --reference is required for the evrard test", file=sys.stderr)
        return 1
    snapshot = load_snapshot(args.snapshot)
    summary = load_run_summary(args.summary)
    record = build_record(
        args.test, snapshot, summary, args.reference, args.n, args.sod_variant, args.gresho_radius
    )
    record["summary"] = args.summary
    write_json(args.out, record)
    l1 = ", ".join(
        f"{k}={v:.4g}" if isinstance(v, float) and not math.isnan(v) else f"{k}=nan"
        for k, v in record["l1"].items()
    )
    print(f"score: {args.test} {record['scheme']}/{record['kernel']} n={record['n']}: {l1}")
    return 0
