"""The cost plan of a study config: its jobs, their threads, and their predicted cost and wall time.

    bash scripts/plan.sh --configfile configs/full.yaml [--nodes K --cores-per-node C]
    /usr/bin/python3 -m pipelines.cost_model calibrate DIR... --out configs/cost_calibration.json

The jobs are those of the Snakemake workflow (pipelines/common.smk: RUNS and GLASSES), expanded here
from the config alone so that planning runs nothing: one glass per (glass scheme, kernel, size),
faithful or fast (glass.mode) or tiled (glass.tile: sizes built from k^3 copies of a base glass,
ics/tiled_glass.py), the grid, IC and score Python jobs, and one engine run per (test, scheme,
kernel, N, variant). Threads per job: `threads`, or with `threads_by_n` (label side -> threads) the
entry of the largest side <= the job's particle count^(1/3). Wall times come from a list schedule
(longest job first, after what it needs) on `--local-cores` cores (this machine; engine runs there
take min(threads, cores) threads, as Snakemake caps them) and on K nodes x C cores.
"""

from __future__ import annotations

import argparse
import copy
import heapq
import json
import shlex
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import yaml

from pipelines.cost_model import (CALIBRATION, GLASS, ROOT, TESTS, Cost, CostError, CostModel, calibrate,
                                  step_counts_from)
from toolbox.atomic import write_text

BASE = "base"
PY_STAGE = "python jobs"


def _load_config(paths: list[str]) -> dict[str, Any]:
    """The merged config (later files win; configs/study.yaml if none), as Snakemake does."""
    cfg: dict[str, Any] = {}
    for p in paths or [str(ROOT / "configs" / "study.yaml")]:
        try:
            data = yaml.safe_load(Path(p).read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise CostError(f"{p}: cannot read the config ({exc})") from exc
        cfg.update(data)
    return cfg


def _schemes(value: Any) -> list[str]:
    if value in (None, "available", "all"):  # as common.smk without a binary: the scheme files
        return sorted(p.stem for p in (ROOT / "configs" / "schemes").glob("*.yaml"))
    return [str(s) for s in value]


def threads_for(cfg: dict[str, Any], particles: int) -> int:
    """Threads of a job of ``particles`` (threads_by_n: side -> threads, else `threads`)."""
    table = {int(k): int(v) for k, v in (cfg.get("threads_by_n") or {}).items()}
    side = round(particles ** (1.0 / 3.0))
    fits = [k for k in table if k <= side]
    return table[max(fits)] if fits else int(cfg.get("threads", 2))


def tile_spec(cfg: dict[str, Any]) -> dict[str, Any] | None:
    """glass.tile as {sizes: set, base: M, relax_crossings: E or None}, or None."""
    tile = (cfg.get("glass") or {}).get("tile")
    if not tile or not tile.get("sizes"):
        return None
    base = int(tile["base"])
    sizes = {int(s) for s in tile["sizes"]}
    for s in sizes:
        if s % base or s <= base:
            raise CostError(f"glass.tile.sizes: {s} is not a multiple (> 1) of glass.tile.base {base}")
    relax = tile.get("relax_crossings")
    return {"sizes": sizes, "base": base, "relax_crossings": float(relax) if relax else None}


def study_runs(cfg: dict[str, Any]) -> list[dict[str, Any]]:
    """(test, scheme, kernel, n, variant) of every engine run, as pipelines/common.smk lists them."""
    schemes = _schemes(cfg.get("schemes", "available"))
    kernels = [str(k) for k in cfg.get("kernels") or ["wendland-c2"]]
    tests = {t: s for t, s in (cfg.get("tests") or {}).items() if s}
    runs = [dict(test=t, scheme=s, kernel=k, n=int(n), variant=BASE)
            for t, spec in tests.items() for s in schemes for k in kernels for n in spec["n"]]
    scans = cfg.get("scan") or []
    for scan in [scans] if isinstance(scans, dict) else scans:
        for t in scan.get("tests") or list(tests):
            fid = int(tests[t].get("fiducial") or max(tests[t]["n"]))
            for s in _schemes(scan.get("schemes")):
                for k in scan.get("kernels") or kernels:
                    for n in scan.get("n") or [fid]:
                        for v in scan["values"]:
                            runs.append(dict(test=t, scheme=s, kernel=str(k), n=int(n),
                                             variant=f"{scan['parameter']}={v}"))
    return runs


def glass_sizes(test: str, n: int) -> list[int]:
    return [] if test == "evrard" else [2 * n, n] if test == "sod" else [n]


class StudyPlan:
    """Every job of a study config with its predicted cost."""

    def __init__(self, cfg: dict[str, Any], model: CostModel, glass_option: str = "config",
                 cluster_serial_fraction: float | None = None):
        self.cfg, self.model = cfg, model
        # The cluster's parallel efficiency (Amdahl f; this machine's by default: its 2 cores are
        # all the engine's thread scaling measured here).
        self.cluster_model = copy.copy(model)
        if cluster_serial_fraction is not None:
            self.cluster_model.serial_fraction = cluster_serial_fraction
        glass_cfg = cfg.get("glass") or {}
        self.mode = str(glass_cfg.get("mode", "fast"))
        self.end_crossings = glass_cfg.get("end_crossings") if self.mode == "fast" else None
        self.tile = tile_spec(cfg) if glass_option in ("config", "tiled") else None
        if glass_option == "tiled" and self.tile is None:
            raise CostError("glass.tile: the config tiles no glass size")
        self.glass_scheme = glass_cfg.get("scheme")
        self.runs = study_runs(cfg)
        self.jobs: list[Cost] = []
        self._glass_jobs()
        self._run_jobs()

    def threads(self, particles: int) -> int:
        return threads_for(self.cfg, particles)

    def glass_label(self, scheme: str, kernel: str, n: int) -> str:
        return f"glass/{scheme}/{kernel}/n{n}"

    def _glass_jobs(self) -> None:
        needed = sorted({(self.glass_scheme or r["scheme"], r["kernel"], g)
                         for r in self.runs for g in glass_sizes(r["test"], r["n"])})
        tiled = {x for x in needed if self.tile and x[2] in self.tile["sizes"]}
        relaxed = {x for x in needed if x not in tiled}
        relaxed |= {(s, k, self.tile["base"]) for s, k, _ in tiled} if self.tile else set()
        for s, k, n in sorted(relaxed):
            label = self.glass_label(s, k, n)
            self.jobs.append(self.model.python_job(n**3, f"grid/n{n}/{s}/{k}", PY_STAGE))
            self.jobs.append(self.model.glass(s, k, n, self.mode, self.threads(n**3),
                                              end_crossings=self.end_crossings, label=label))
        for s, k, n in sorted(tiled):
            base = self.glass_label(s, k, self.tile["base"])
            tile = self.model.python_job(n**3, f"tile/{s}/{k}/n{n}", PY_STAGE, needs=[base])
            self.jobs.append(tile)
            if self.tile["relax_crossings"]:
                relax = self.model.glass(s, k, n, "fast", self.threads(n**3),
                                         end_crossings=self.tile["relax_crossings"],
                                         label=self.glass_label(s, k, n))
                relax.needs = [tile.label]
                self.jobs.append(relax)
            else:
                tile.label = self.glass_label(s, k, n)
        for s, k, n in sorted(needed):
            self.jobs.append(self.model.python_job(n**3, f"quality/{s}/{k}/n{n}", PY_STAGE,
                                                   needs=[self.glass_label(s, k, n)]))

    def _run_jobs(self) -> None:
        for r in self.runs:
            label = f"{r['test']}/{r['scheme']}/{r['kernel']}/n{r['n']}"
            stage = r["test"] if r["variant"] == BASE else "scans"
            if r["variant"] != BASE:
                label += f"/{r['variant']}"
            particles = self.model.particles(r["test"], r["n"])
            glasses = [self.glass_label(self.glass_scheme or r["scheme"], r["kernel"], g)
                       for g in glass_sizes(r["test"], r["n"])]
            ic = self.model.python_job(particles, f"ic/{label}", PY_STAGE, needs=glasses)
            run = self.model.run(r["test"], r["scheme"], r["kernel"], r["n"],
                                 self.threads(particles), label=label, stage=stage)
            run.needs = [ic.label]
            score = self.model.python_job(particles, f"score/{label}", PY_STAGE, needs=[label])
            self.jobs += [ic, run, score]

    # ---- schedules
    def schedule(self, nodes: int, cores: int, jobs: list[Cost] | None = None,
                 local: bool = False) -> float:
        """Makespan (s) of a list schedule of ``jobs`` on nodes x cores (longest job first
        among the jobs whose inputs are done). ``local``: runs take min(threads, cores)."""
        jobs = self.jobs if jobs is None else jobs
        index = {j.label: j for j in jobs}
        waiting = {j.label: {n for n in j.needs if n in index} for j in jobs}
        users = defaultdict(list)
        for j in jobs:
            for n in waiting[j.label]:
                users[n].append(j.label)
        free = [[0.0] * cores for _ in range(nodes)]
        done: dict[str, float] = {}
        ready = [(-self._wall(j, cores, local), j.label, 0.0) for j in jobs if not waiting[j.label]]
        heapq.heapify(ready)
        while ready:
            _, label, at = heapq.heappop(ready)
            job = index[label]
            t = self._threads(job, cores, local)
            best = None
            for node in free:
                order = sorted(range(cores), key=lambda c: node[c])
                start = max(at, node[order[t - 1]])
                if best is None or start < best[0]:
                    best = (start, node, order[:t])
            start, node, chosen = best
            end = start + self._wall(job, cores, local)
            for c in chosen:
                node[c] = end
            done[label] = end
            for u in users[label]:
                waiting[u].discard(label)
                if not waiting[u]:
                    at_u = max(done[n] for n in index[u].needs if n in index)
                    heapq.heappush(ready, (-self._wall(index[u], cores, local), u, at_u))
        return max(done.values(), default=0.0)

    def _threads(self, job: Cost, cores: int, local: bool) -> int:
        return max(1, min(job.threads, cores))

    def _wall(self, job: Cost, cores: int, local: bool) -> float:
        return job.wall(self._threads(job, cores, local), self.model if local else self.cluster_model)

    def stages(self) -> list[str]:
        order = [GLASS] + list(TESTS) + ["scans", PY_STAGE]
        return [s for s in order if any(j.stage == s for j in self.jobs)]

    def summary(self, nodes: int, cores: int, local_cores: int) -> dict[str, Any]:
        """Per stage and in all: jobs, core-hours (threads x wall at the cluster's threads), wall
        here and on the cluster (each stage alone; the total is the whole DAG's schedule)."""
        out = {}
        for stage in self.stages() + ["total"]:
            jobs = self.jobs if stage == "total" else [j for j in self.jobs if j.stage == stage]
            out[stage] = {
                "jobs": len(jobs),
                "core_hours": sum(self._threads(j, cores, False) * self._wall(j, cores, False)
                                  for j in jobs) / 3600.0,
                "wall_here_hours": self.schedule(1, local_cores, jobs, local=True) / 3600.0,
                "wall_cluster_hours": self.schedule(nodes, cores, jobs) / 3600.0,
                "max_mem_mb": max((j.mem_mb for j in jobs), default=0.0),
            }
        return out


# ------------------------------------------------------------------------------- command line
def _hours(h: float) -> str:
    if h < 1:
        return f"{h * 60:.1f} min"
    if h < 48:
        return f"{h:.2f} h"
    return f"{h:.0f} h ({h / 24:.0f} d)"


def format_summary(title: str, summary: dict[str, Any], nodes: int, cores: int, local: int) -> str:
    head = f"{'stage':<12} {'jobs':>6} {'core-hours':>12} {'wall here (' + str(local) + ' cores)':>22} " \
           f"{f'wall on {nodes} x {cores} cores':>24} {'max mem':>10}"
    lines = [title, head, "-" * len(head)]
    for stage, s in summary.items():
        lines.append(f"{stage:<12} {s['jobs']:>6} {s['core_hours']:>12.2f} {_hours(s['wall_here_hours']):>22} "
                     f"{_hours(s['wall_cluster_hours']):>24} {s['max_mem_mb'] / 1024:>8.2f} G")
    return "\n".join(lines)


def cmd_plan(args: argparse.Namespace) -> int:
    cfg = _load_config(args.configfile)
    model = CostModel.load(args.calibration)
    options = ["config"] + (["faithful"] if tile_spec(cfg) else [])
    if args.glass != "both":
        options = [args.glass]
    result = {}
    for option in options:
        plan = StudyPlan(cfg, model, glass_option=option,
                         cluster_serial_fraction=args.cluster_serial_fraction)
        result[option] = plan.summary(args.nodes, args.cores_per_node, args.local_cores)
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    names = ", ".join(args.configfile or ["configs/study.yaml"])
    for option, summary in result.items():
        tile = tile_spec(cfg)
        what = {"config": "glasses as configured" + (
            f" (sizes {sorted(tile['sizes'])} tiled from {tile['base']}^3)" if tile else ""),
                "faithful": f"every glass relaxed in mode {cfg.get('glass', {}).get('mode', 'fast')}",
                "tiled": "tiled glasses"}[option]
        print(format_summary(f"Cost plan of {names}: {what}", summary, args.nodes,
                             args.cores_per_node, args.local_cores))
        print()
    print(f"Model: pipelines/cost_model.py, calibration {args.calibration}. Core-hours: threads x "
          f"wall at the cluster's threads per job; walls: list schedules of the DAG.")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    out = Path(args.out)
    previous = json.loads(out.read_text(encoding="utf-8")) if out.exists() else None
    steps = step_counts_from(Path(args.steps_from), args.steps_session) if args.steps_from else (
        (previous or {}).get("step_counts") if args.keep_step_counts else None)
    data = calibrate([Path(d) for d in args.results], previous, steps,
                     [Path(d) for d in args.thread_pairs or []])
    if args.serial_fraction is not None or args.speed is not None:
        data["parallel"] = {"serial_fraction": args.serial_fraction or 0.0, "speed": args.speed or 1.0,
                            "source": args.parallel_source or "given on the command line"}
    if args.note:
        data["notes"] = args.note
    data["command"] = "/usr/bin/python3 -m pipelines.cost_model " + " ".join(
        shlex.quote(a) for a in args.argv)
    text = json.dumps(data, indent=1) + "\n"
    CostModel(data, str(out))  # refuse to write a calibration the model cannot use
    write_text(out, text)
    print(f"calibrate: {len(data['runs'])} runs, {len(data['glasses'])} glasses, "
          f"{len(data['python_jobs'])} python jobs -> {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python3 -m pipelines.cost_model", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plan", help="the cost plan of a study config")
    p.add_argument("--configfile", action="append", help="study config (repeatable; configs/study.yaml)")
    p.add_argument("--calibration", default=str(CALIBRATION))
    p.add_argument("--nodes", type=int, default=4)
    p.add_argument("--cores-per-node", type=int, default=64)
    p.add_argument("--local-cores", type=int, default=2, help="cores of this machine (2)")
    p.add_argument("--glass", choices=("both", "config", "faithful", "tiled"), default="both",
                   help="glass option(s) to price (both: as configured and untiled)")
    p.add_argument("--cluster-serial-fraction", type=float,
                   help="Amdahl serial fraction of the cluster's runs (default: the calibration's)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_plan)
    p = sub.add_parser("calibrate", help="write the calibration file from results directories")
    p.add_argument("results", nargs="+", help="results/<study> directories")
    p.add_argument("--out", default=str(CALIBRATION))
    p.add_argument("--serial-fraction", type=float, help="Amdahl serial fraction f of eff(T)")
    p.add_argument("--speed", type=float, help="quiet machine's speed / the calibration runs' (1)")
    p.add_argument("--parallel-source", help="where f comes from (stored with it)")
    p.add_argument("--note", action="append", help="a note stored in the file (repeatable)")
    p.add_argument("--thread-pairs", action="append",
                   help="results dir of multi-thread twins of calibration runs (bench/thread_pairs.sh): "
                        "fits parallel.speed (repeatable)")
    p.add_argument("--steps-from", help="also the step counts of a bench/study_time.md session")
    p.add_argument("--steps-session", type=int, default=8, help="that session (8)")
    p.add_argument("--keep-step-counts", action="store_true",
                   help="keep the previous file's step_counts")
    p.set_defaults(func=cmd_calibrate)
    return parser


def main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    args.argv = list(argv)
    for name in ("nodes", "cores_per_node", "local_cores"):
        if getattr(args, name, 1) is not None and getattr(args, name, 1) < 1:
            sys.stderr.write(f"cost_model: --{name.replace('_', '-')} must be >= 1\n")
            return 1
    try:
        return args.func(args)
    except CostError as exc:
        sys.stderr.write(f"cost_model: {exc}\n")
        return 1
