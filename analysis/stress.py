"""Stress-suite classification (``analysis stress-classify``): one JSON record per run.

A run is one of
* ``ran``: the engine finished and every check of the scene (stress/<scene>.yaml, ``check:``)
  is within its limit;
* ``failed check``: the engine stopped with a numerical failure (exit 2: the reason names the
  health check and the time) or crashed;
* ``timeout``: the run was killed at the pipeline's wall limit;
* ``wrong answer``: the engine finished, but the error against the exact answer or a
  conservation figure is beyond the scene's limit.

Error figure (scenes with an exact answer): the relative L1 norm
sum_i |Q_i - Q_exact(x_i)| / sum_i |Q_exact(x_i)| over the particles of the scene's region.
Conservation figures come from statistics.txt: the largest |E_tot(t) - E_tot(0)| over the run
divided by E_kin(0) + E_therm(0) + |E_pot(0)| (never ~0, unlike E_tot itself for a bound
system), the relative mass change, and the largest |p(t) - p(0)| divided by sqrt(2 M max E_kin)
(the momentum all the kinetic energy would carry in one direction).
For a failed run the error is taken, where possible, on the engine's last-good-state snapshot
(<basename>_failed.hdf5) at its own time.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from toolbox.atomic import write_json
from toolbox.cli import read_yaml
from analysis.snapshot import GAMMA, Snapshot, load_run_summary, load_snapshot

OUTCOMES = ("ran", "wrong answer", "failed check", "timeout")


def load_scene(path: str | Path) -> dict[str, Any]:
    """A stress scene file; the scene name defaults to the file's stem."""
    scene = read_yaml(path) or {}
    if not isinstance(scene, dict):
        raise ValueError(f"{path}: must be a mapping of keys")
    scene.setdefault("scene", Path(path).stem)
    scene.setdefault("check", {})
    return scene


# ----------------------------------------------------------------------------- error figures
def relative_l1(observed: np.ndarray, expected: np.ndarray) -> float:
    if observed.size == 0:
        return math.nan
    denominator = float(np.sum(np.abs(expected)))
    return float(np.sum(np.abs(observed - expected)) / denominator) if denominator > 0 else math.nan


def _error_sedov(snap: Snapshot, check: dict[str, Any]) -> tuple[float, int]:
    from analysis.exact.sedov import sedov_solution

    sol = sedov_solution(snap.time, energy=float(check.get("energy", 1.0)),
                         p0=float(check.get("p0", 1e-6)))
    lo, hi = check.get("region", [0.5, 1.3])
    r = snap.spherical_radius()
    mask = (r > lo * sol.shock_radius) & (r < hi * sol.shock_radius)
    return relative_l1(snap.pressures[mask], sol.evaluate(r[mask], "pressure")), int(mask.sum())


def _error_noh(snap: Snapshot, check: dict[str, Any]) -> tuple[float, int]:
    from analysis.exact.noh import NohSolution

    sol = NohSolution(time=snap.time, speed=float(check.get("speed", 1.0)))
    lo, hi = check.get("region", [0.25, 0.85])
    r = snap.spherical_radius()
    mask = (r > lo * sol.shock_radius) & (r < hi * sol.shock_radius)
    quantity = str(check.get("quantity", "density"))
    observed = {"density": snap.densities, "pressure": snap.pressures}[quantity][mask]
    return relative_l1(observed, sol.evaluate(r[mask], quantity)), int(mask.sum())


def _error_riemann(snap: Snapshot, check: dict[str, Any]) -> tuple[float, int]:
    from analysis.exact.sod import State, solve_riemann

    left, right = check["left"], check["right"]
    sol = solve_riemann(State(float(left["rho"]), 0.0, float(left["p"])),
                        State(float(right["rho"]), 0.0, float(right["p"])),
                        x0=float(check.get("x0", 1.0)))
    speeds = sol.wave_speeds()
    margin = float(check.get("margin", 0.05))
    lo = sol.x0 + speeds["left_head"] * snap.time - margin
    hi = sol.x0 + speeds["right_head"] * snap.time + margin
    x = snap.coordinates[:, 0]
    mask = (x > lo) & (x < hi)
    quantity = str(check.get("quantity", "density"))
    observed = {"density": snap.densities, "pressure": snap.pressures}[quantity][mask]
    return relative_l1(observed, sol.sample(x[mask], snap.time)[quantity]), int(mask.sum())


def _error_gresho(snap: Snapshot, check: dict[str, Any]) -> tuple[float, int]:
    from analysis.exact.gresho import azimuthal_velocity

    lo, hi = check.get("region", [0.02, 0.6])
    d = snap.offsets()
    radius = np.hypot(d[:, 0], d[:, 1])
    mask = (radius > lo) & (radius < hi)
    vphi = (-d[mask, 1] * snap.velocities[mask, 0] + d[mask, 0] * snap.velocities[mask, 1]) / radius[mask]
    return relative_l1(vphi, azimuthal_velocity(radius[mask])), int(mask.sum())


def uniform_figures(snap: Snapshot) -> dict[str, float]:
    """Density scatter std/mean and v_rms over the mean sound speed (a gas that should stay
    uniform and at rest)."""
    rho = snap.densities
    c_s = float(np.mean(np.sqrt(GAMMA * np.clip(snap.pressures, 0, None) / rho)))
    v_rms = float(np.sqrt(np.mean(np.sum(snap.velocities**2, axis=1))))
    return {"density_scatter": float(np.std(rho) / np.mean(rho)),
            "v_rms_over_c_s": v_rms / c_s if c_s > 0 else math.nan}


ERRORS = {"sedov": _error_sedov, "noh": _error_noh, "riemann": _error_riemann,
          "gresho": _error_gresho}
KINDS = tuple(ERRORS) + ("uniform", "conservation")


# ----------------------------------------------------------------------------- conservation
def read_statistics(path: str | Path) -> dict[str, np.ndarray] | None:
    """statistics.txt as columns (docs/formats.md); None if absent or without rows."""
    p = Path(path)
    if not p.exists():  # a killed run leaves the file under its temporary name
        p = p.with_name(p.name + ".tmp")
    if not p.exists():
        return None
    lines = p.read_text(encoding="utf-8").splitlines()
    header = next((l for l in lines if l.startswith("#")), None)
    rows = [l.split() for l in lines if l.strip() and not l.startswith("#")]
    if header is None or not rows:
        return None
    names = header.lstrip("#").split()
    data = np.array([[float(v) for v in r[: len(names)]] for r in rows if len(r) >= len(names)])
    if data.size == 0:
        return None
    return {name: data[:, i] for i, name in enumerate(names)}


def conservation_figures(stats: dict[str, np.ndarray]) -> dict[str, float]:
    e0 = stats["E_kin"][0] + stats["E_therm"][0] + abs(stats["E_pot"][0])
    m0 = stats["mass"][0]
    p = np.stack([stats["p_x"], stats["p_y"], stats["p_z"]], axis=1)
    p_scale = math.sqrt(2.0 * m0 * float(np.max(stats["E_kin"]))) or 1.0
    return {
        "energy_drift": float(np.max(np.abs(stats["E_tot"] - stats["E_tot"][0])) / e0) if e0 > 0 else math.nan,
        "mass_drift": float(np.max(np.abs(stats["mass"] - m0)) / m0),
        "momentum_drift": float(np.max(np.linalg.norm(p - p[0], axis=1)) / p_scale),
    }


# ----------------------------------------------------------------------------- classification
LIMITS = {"error": "max_error", "energy_drift": "max_energy_drift", "mass_drift": "max_mass_drift",
          "momentum_drift": "max_momentum_drift", "density_scatter": "max_density_scatter",
          "v_rms_over_c_s": "max_v_rms_over_c_s"}


def _snapshot_of(summary: dict[str, Any], run_dir: Path) -> Path | None:
    if summary.get("status") == "ok":
        snaps = summary.get("snapshots") or []
        path = run_dir / snaps[-1] if snaps else None
        return path if path is not None and path.exists() else None
    failed = sorted(run_dir.glob("*_failed.hdf5"))
    return failed[-1] if failed else None


def _violation_text(name: str, check: dict[str, Any]) -> str:
    if not np.isfinite(check["value"]):
        return f"{name} not measurable (no particles in its region or a non-finite value)"
    return f"{name} {check['value']:.3g} > {check['limit']:.3g}"


def _figure_text(name: str, value: float) -> str:
    return f"{name} {value:.3g}"


def classify(scene: dict[str, Any], summary: dict[str, Any], run_dir: str | Path) -> dict[str, Any]:
    """The stress record of one run (see the module docstring)."""
    run_dir = Path(run_dir)
    check = scene.get("check") or {}
    kind = str(check.get("kind", "conservation"))
    if kind not in KINDS:
        raise ValueError(f"scene {scene.get('scene')}: unknown check kind {kind!r} (known: {KINDS})")
    figures: dict[str, float] = {}
    snap_path = _snapshot_of(summary, run_dir)
    error_time = None
    if snap_path is not None:
        try:
            snap = load_snapshot(snap_path)
        except (OSError, KeyError) as err:
            snap = None
            figures_note = f"snapshot unreadable: {err}"
        else:
            figures_note = ""
            error_time = snap.time
            if kind in ERRORS and snap.time > 0:  # the exact answers are singular at t = 0
                figures["error"], _ = ERRORS[kind](snap, check)
            elif kind == "uniform":
                figures.update(uniform_figures(snap))
    else:
        figures_note = ""
    stats = read_statistics(run_dir / "statistics.txt")
    if stats is not None:
        figures.update(conservation_figures(stats))
    checks = {}
    for name, value in figures.items():
        limit = check.get(LIMITS[name])
        if limit is None:
            continue
        ok = bool(np.isfinite(value) and value <= float(limit))
        checks[name] = {"value": value, "limit": float(limit), "ok": ok}

    engine_ok = summary.get("status") == "ok"
    if not engine_ok:
        outcome = "timeout" if summary.get("timeout") else "failed check"
        explanation = str(summary.get("reason") or "engine failed without a reason")
        if "error" in figures and np.isfinite(figures["error"]):
            explanation += f" (error {figures['error']:.3g} at t = {error_time:.4g})"
    else:
        bad = [n for n, c in checks.items() if not c["ok"]]
        outcome = "wrong answer" if bad else "ran"
        if bad:
            explanation = "; ".join(_violation_text(n, checks[n]) for n in bad)
        else:
            explanation = ", ".join(_figure_text(n, checks[n]["value"]) for n in checks) or "no checks"
    if figures_note:
        explanation += f" ({figures_note})"
    return {
        "scene": scene["scene"], "title": scene.get("title") or scene["scene"], "kind": kind,
        "limits": {k: float(v) for k, v in check.items() if k.startswith("max_")}, "outcome": outcome,
        "explanation": explanation.splitlines()[0] if explanation else "",
        "engine_status": summary.get("status"), "reason": summary.get("reason") or "",
        "time_reached": summary.get("time_reached"), "time_end": summary.get("time_end"),
        "error": figures.get("error"), "error_time": error_time, "figures": figures,
        "checks": checks, "wall_seconds": summary.get("wall_seconds"), "steps": summary.get("steps"),
        "num_particles": summary.get("num_particles"), "threads": summary.get("threads"),
        "snapshot": str(snap_path) if snap_path else None,
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scene", required=True, help="stress/<scene>.yaml")
    parser.add_argument("--summary", required=True, help="run_summary.json of the run")
    parser.add_argument("--scheme", required=True)
    parser.add_argument("--kernel", required=True)
    parser.add_argument("--out", required=True, help="output JSON record")


def run_cli(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    summary = load_run_summary(args.summary)
    record = classify(scene, summary, Path(args.summary).parent)
    record.update(scheme=args.scheme, kernel=args.kernel, summary=args.summary,
                  label=f"{record['scene']}/{args.scheme}/{args.kernel}")
    write_json(args.out, record)
    print(f"stress-classify: {record['label']}: {record['outcome']}: {record['explanation']}")
    return 0
