"""Predicted vs measured wall time of the default study (configs/study.yaml), per run and stage.

    /usr/bin/python3 bench/cost_check.py [--session 8] [--fit-session 7]

Measured: the per-run tables of bench/study_time.md (one per session; 2 threads a run, one run at
a time, `--cores 2`). Predicted: pipelines/cost_model.py with configs/cost_calibration.json.
--fit-session S prints the Amdahl serial fraction f that makes the model's engine time equal
session S's (how the calibration's `parallel` entry was obtained); it is not used here.
"""
from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # a script outside the packages: the repository on its path
from pipelines.cost_model import CostModel, study_time_sessions  # noqa: E402
from pipelines.cost_plan import StudyPlan, _load_config  # noqa: E402

STAGES = ("glass", "sedov", "gresho", "sod", "evrard")


def predict(model: CostModel, row: dict) -> tuple[float, int]:
    if row["stage"] == "glass":
        cost = model.glass(row["scheme"], "wendland-c2", row["n"], "fast")
    else:
        cost = model.run(row["stage"], row["scheme"], "wendland-c2", row["n"])
    return cost.wall(2, model), cost.steps


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--session", type=int, default=8)
    ap.add_argument("--fit-session", type=int)
    ap.add_argument("--calibration", default=str(ROOT / "configs" / "cost_calibration.json"))
    args = ap.parse_args(argv)
    model = CostModel.load(args.calibration)
    data = study_time_sessions(ROOT / "bench" / "study_time.md")
    if args.fit_session:
        rows = [r for r in data[args.fit_session]["rows"] if r["status"] == "ok"]
        core = sum(predict(model, r)[0] * 2 * model.efficiency(2) * model.speed for r in rows)
        measured = sum(r["wall"] for r in rows)
        ratio = core / (2 * measured)
        print(f"session {args.fit_session}: one-thread CPU seconds {core:.0f}, measured engine wall "
              f"{measured:.0f} s on 2 threads: eff(2) x speed = {ratio:.3f}"
              + (f" (serial fraction f = {1 / ratio - 1:.3f})" if ratio < 1 else
                 " (> 1: f = 0, speed = this ratio)"))
        return 0
    session = data[args.session]
    rows = [r for r in session["rows"] if r["status"] == "ok"]
    stage_pred, stage_meas = defaultdict(float), defaultdict(float)
    print("| stage | scheme | N | steps measured | steps predicted | wall measured (s) | wall predicted (s) | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        wall, steps = predict(model, r)
        stage_pred[r["stage"]] += wall
        stage_meas[r["stage"]] += r["wall"]
        print(f"| {r['stage']} | {r['scheme']} | {r['n']} | {r['steps']} | {steps} | {r['wall']:.1f} "
              f"| {wall:.1f} | {wall / r['wall']:.2f} |")
    print()
    print("| stage | measured (s) | predicted (s) | error |")
    print("|---|---|---|---|")
    for s in STAGES:
        if s in stage_meas:
            print(f"| {s} | {stage_meas[s]:.0f} | {stage_pred[s]:.0f} | "
                  f"{100 * (stage_pred[s] / stage_meas[s] - 1):+.0f} % |")
    tm, tp = sum(stage_meas.values()), sum(stage_pred.values())
    print(f"| engine runs, all | {tm:.0f} | {tp:.0f} | {100 * (tp / tm - 1):+.1f} % |")
    plan = StudyPlan(_load_config([str(ROOT / "configs" / "study.yaml")]), model)
    here = plan.schedule(1, 2, local=True)
    if session["total"]:
        print(f"| study end to end (plan, `--cores 2`) | {session['total']} | {here:.0f} | "
              f"{100 * (here / session['total'] - 1):+.1f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
