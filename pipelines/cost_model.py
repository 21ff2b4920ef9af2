"""Cost model of a study: what each engine run and glass costs, before it runs.

    /usr/bin/python3 -m pipelines.cost_model calibrate results/calib [...] --out configs/cost_calibration.json
    /usr/bin/python3 -m pipelines.cost_model plan --configfile configs/full.yaml [--nodes K --cores-per-node C]
    (bash scripts/plan.sh wraps `plan`; pipelines/resources.smk gives every rule its threads,
    mem_mb and runtime from the same model)

Per engine run (test, scheme, kernel, N) the model predicts, from the calibration file
(configs/cost_calibration.json, measured runs of this engine, see `calibrate`):

- particles = c_test N^3, c_test measured (1 for Sedov and Gresho; Sod label N holds a (2N)^3 and
  an N^3 glass half each; Evrard a sphere cut from a cube);
- steps: measured at the calibrated N; elsewhere steps_ref (N / N_ref)^alpha_test, alpha_test the
  median exponent of the schemes calibrated at two N of the test, at least 1 (the CFL condition,
  dt ~ h ~ 1/N, docs/physics.md 3.1) beyond the largest calibrated N, and never below the dt_max
  floor 2^ceil(log2(t_end / dt_max)) of the time bins;
- particle updates = particles x updates per particle: at least the time-bin floor (every particle
  is updated at least t_end / dt_max times), plus the measured excess over the floor (particles on
  shorter bins) scaled like the steps;
- core-seconds = updates / throughput, the throughput (particle updates per CPU second, one
  thread) measured per test, scheme and kernel; a kernel not calibrated for a scheme takes the
  median ratio of the kernels calibrated side by side; a (test, scheme) never run takes the
  scheme's throughput on other tests times the test's ratio to them in schemes run on both; the
  N trend comes from the schemes calibrated at two N;
- wall seconds on T threads = core-seconds / (T eff(T) speed), eff(T) = 1 / (1 + f (T - 1))
  (Amdahl) and speed (a quiet machine's CPU second against the calibration runs') in the
  calibration file's `parallel` section;
- memory: peak RSS = a + b particles per scheme (least squares over its runs).

Glasses: a fast glass's steps are measured (1024 at every N: its end time and its step both scale
with the spacing); a faithful glass (t = 100) takes the steps measured at its N (calibration
`faithful_glass_steps`: 16384 at N = 16 and 32, the dt_max floor t_end / 2^14), beyond the largest
measured N twice as many per doubling of N (the CFL step ~ 1/N, in power-of-2 time bins); a tiled glass costs its faithful base glass (once per scheme and
kernel) plus an optional short fast relaxation of the tiled set. Python jobs (grid, ICs, scores,
figures) cost a + b particles CPU seconds and MB, fitted to the Snakemake benchmark files.
"""

from __future__ import annotations

import csv
import json
import math
import os
import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

ROOT = Path(__file__).resolve().parent.parent

CALIBRATION = ROOT / "configs" / "cost_calibration.json"
TESTS = ("sedov", "gresho", "sod", "evrard")
GLASS = "glass"
REFERENCE_KERNEL = "wendland-c2"
#: The scheme whose glass throughput is measured; other schemes scale it by their Gresho ratio.
GLASS_REFERENCE_TEST = "gresho"
#: Requests: memory = MEM_FACTOR x predicted peak + MEM_SLACK_MB; runtime = RUNTIME_FACTOR x
#: predicted wall + RUNTIME_SLACK_MIN (the machine's speed drifts by +-25 %, bench/study_time.md).
MEM_FACTOR, MEM_SLACK_MB = 1.5, 256
RUNTIME_FACTOR, RUNTIME_SLACK_MIN = 2.0, 5


class CostError(Exception):
    """Bad calibration or config (one line, names the file and field)."""


# ------------------------------------------------------------------------------- time bins
def _test_times() -> dict[str, tuple[float, float]]:
    """(t_end, dt_max) of each test and of the faithful glass, from the ics tools."""
    from ics import evrard, glass, gresho, sedov, sod
    return {"sedov": (sedov.T_END, sedov.DT_MAX), "gresho": (gresho.T_END, gresho.DT_MAX),
            "sod": (sod.T_END, sod.DT_MAX), "evrard": (evrard.T_END, evrard.DT_MAX),
            "faithful": (glass.FAITHFUL_T_END, glass.GLASS_DT_MAX)}


def step_floor(t_end: float, dt_max: float) -> int:
    """Fewest steps a run can take: the time bins are t_end / 2^k, at most dt_max."""
    return 2 ** max(0, math.ceil(math.log2(t_end / dt_max - 1e-12)))


def fast_glass_end_time(n: int, end_crossings: float | None = None) -> float:
    """End time of the fast glass relaxation of an n^3 grid (ics/glass.py)."""
    from ics import glass
    from ics.grid import make_grid
    t_x = glass.crossing_time(make_grid(4, jitter=0.0)) * 4.0 / n   # dx / c_s, dx = 1/n
    crossings = glass.FAST_END_CROSSINGS if end_crossings is None else end_crossings
    return min(crossings * t_x, glass.FAST_MAX_FRACTION * glass.FAITHFUL_T_END)


# ------------------------------------------------------------------------------- calibration
def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise CostError(f"{path}: cannot read ({exc})") from exc


def _bench(path: Path) -> tuple[float, float] | None:
    """(CPU seconds, max RSS MB) of a Snakemake benchmark file, or None. The CPU time, not the
    wall time: on a loaded machine a one-second Python job waits many seconds for a core."""
    try:
        rows = list(csv.DictReader(path.open(encoding="utf-8"), delimiter="\t"))
        cpu = float(rows[-1]["cpu_time"])
        return (cpu, float(rows[-1]["max_rss"])) if cpu > 0 else None  # 0: not sampled
    except (OSError, KeyError, ValueError, IndexError):
        return None


def _engine_record(summary_path: Path) -> dict[str, Any] | None:
    s = _read_json(summary_path)
    if s.get("status") != "ok":
        return None
    cpu_path = summary_path.parent / "engine_cpu.json"
    if cpu_path.exists():
        cpu = _read_json(cpu_path)
        core_seconds = float(cpu["user_seconds"]) + float(cpu["system_seconds"])
        source, load = "engine_cpu.json", cpu.get("load_average")
    else:  # an older run: its wall time on all its threads (right on an idle machine only)
        core_seconds = float(s["wall_seconds"]) * int(s["threads"])
        source, load = "wall x threads", None
    return dict(scheme=s["scheme"], kernel=s["kernel"], particles=int(s["num_particles"]),
                steps=int(s["steps"]), updates=int(s["particle_updates"]),
                core_seconds=round(core_seconds, 3), wall_seconds=float(s["wall_seconds"]),
                threads=int(s["threads"]), peak_memory_mb=float(s["peak_memory_mb"]),
                time_end=float(s["time_end"]), commit=s.get("git_commit", ""),
                cpu_source=source, load_average=load)


def _glass_mode(params_path: Path) -> str:
    import yaml
    p = yaml.safe_load(params_path.read_text(encoding="utf-8"))
    return "fast" if float((p.get("Relaxation") or {}).get("damping_time") or 0) > 0 else "faithful"


def collect(results: Path) -> dict[str, list[dict[str, Any]]]:
    """Calibration records of one results directory (base runs, glasses, python jobs)."""
    runs, glasses, python = [], [], []
    for path in sorted(results.glob("runs/*/*/*/n*/base/run_summary.json")):
        test, _, _, n = path.parts[-6:-2]
        rec = _engine_record(path)
        if rec:
            runs.append(dict(test=test, n=int(n[1:]), **rec))
    for path in sorted(results.glob("glass/*/*/n*/run_summary.json")):
        rec = _engine_record(path)
        if rec:
            glasses.append(dict(n=int(path.parts[-2][1:]), mode=_glass_mode(path.parent / "glass.yml"),
                                **rec))
    for path in sorted(results.glob("benchmarks/ics/*/*/*/n*.tsv")):
        test, scheme, kernel = path.parts[-4:-1]
        b = _bench(path)
        ic = results / "runs" / test / scheme / kernel / path.stem / "base" / "run_summary.json"
        if b and ic.exists():
            particles = _read_json(ic).get("num_particles")
            if particles:
                python.append(dict(job="ic", particles=int(particles), seconds=b[0], rss_mb=b[1]))
    for path in sorted(results.glob("benchmarks/grid/grid_*.tsv")):
        b = _bench(path)
        if b:
            python.append(dict(job="grid", particles=int(path.stem.split("_")[1]) ** 3,
                               seconds=b[0], rss_mb=b[1]))
    return {"runs": runs, "glasses": glasses, "python_jobs": python}


_ORDINALS = {"third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8, "ninth": 9}


def study_time_sessions(path: Path) -> dict[int, dict[str, Any]]:
    """The per-run tables of bench/study_time.md: per session number, its end-to-end wall
    seconds (from the heading, if given in min and s) and its rows (stage, scheme, N, status,
    wall, steps, threads). Only a session's first table counts."""
    out: dict[int, dict[str, Any]] = {}
    current = None
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            current = next((v for k, v in _ORDINALS.items() if k in line.lower()), None)
            if current in out:
                current = None
            elif current is not None:
                import re
                m = re.search(r"(\d+) min (\d+) s", line) or re.search(r": (\d+) min", line)
                out[current] = {"total": (int(m.group(1)) * 60 + (int(m.group(2)) if m.lastindex == 2 else 0))
                                if m else None, "rows": []}
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if current is None or len(cells) != 8 or cells[0] in ("stage", "---"):
            continue
        try:
            out[current]["rows"].append(dict(stage=cells[0], scheme=cells[1], n=int(cells[2]),
                                             status=cells[3], wall=float(cells[4]),
                                             steps=int(cells[6]), threads=int(cells[7])))
        except ValueError:
            continue
    return out


def step_counts_from(path: Path, session: int) -> list[dict[str, Any]]:
    """Step counts of the default study's runs (Wendland C2) in one session of
    bench/study_time.md: deterministic properties of the engine, unlike its wall times."""
    sessions = study_time_sessions(path)
    if session not in sessions:
        raise CostError(f"{path}: no per-run table of session {session}")
    return [dict(test=r["stage"], scheme=r["scheme"], kernel=REFERENCE_KERNEL, n=r["n"],
                 steps=r["steps"], source=f"{path.name} session {session}")
            for r in sessions[session]["rows"] if r["stage"] in TESTS and r["status"] == "ok"]


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def thread_pairs(runs: list[dict[str, Any]], pair_dirs: Iterable[Path]) -> dict[str, Any]:
    """The `parallel` entry from multi-thread twins of one-thread calibration runs (bench/
    thread_pairs.sh): speed = median over the pairs of one-thread CPU seconds / (T x T-thread
    wall), f = 0. On this 2-CPU machine eff(2) and the speed of a CPU whose neighbour is busy
    cannot be told apart, so the one number holds both (bench/cost_model.md "parallel")."""
    ones = {(r["test"], r["scheme"], r["kernel"], r["n"]): r for r in runs if r["threads"] == 1}
    pairs = []
    for d in pair_dirs:
        for r in collect(d)["runs"]:
            one = ones.get((r["test"], r["scheme"], r["kernel"], r["n"]))
            if one is None or r["threads"] < 2 or r["steps"] != one["steps"]:
                continue
            pairs.append(dict(test=r["test"], scheme=r["scheme"], n=r["n"], threads=r["threads"],
                              one_thread_core_seconds=one["core_seconds"], wall_seconds=r["wall_seconds"],
                              ratio=round(one["core_seconds"] / (r["threads"] * r["wall_seconds"]), 4),
                              source=str(d)))
    if not pairs:
        raise CostError(f"{', '.join(map(str, pair_dirs))}: no multi-thread run with a one-thread "
                        "calibration twin (same test, scheme, kernel, N and steps)")
    speed = statistics.median(p["ratio"] for p in pairs)
    return {"serial_fraction": 0.0, "speed": round(speed, 4), "pairs": pairs,
            "source": f"median of {len(pairs)} thread pairs (one-thread CPU s / (T x T-thread wall)): "
                      "this machine's T-thread factor eff(T) x speed; f (the scaling beyond 2 threads) "
                      "is not measurable on 2 CPUs"}


def calibrate(dirs: Iterable[Path], previous: dict[str, Any] | None,
              step_counts: list[dict[str, Any]] | None = None,
              pair_dirs: list[Path] | None = None) -> dict[str, Any]:
    """The calibration file's content from the runs in ``dirs`` (and extra ``step_counts``);
    `parallel` from the thread pairs in ``pair_dirs`` if given, else kept from ``previous``
    with `notes` (see bench/cost_model.md)."""
    out: dict[str, Any] = {"format": 1, "runs": [], "glasses": [], "python_jobs": [],
                           "step_counts": list(step_counts or [])}
    for d in dirs:
        if not d.is_dir():
            raise CostError(f"{d}: not a results directory")
        got = collect(d)
        for key in ("runs", "glasses", "python_jobs"):
            out[key] += [dict(r, source=str(d)) for r in got[key]]
    if not out["runs"]:
        raise CostError("no successful base run (runs/*/*/*/n*/base/run_summary.json) found")
    loads = [r["load_average"][0] for r in out["runs"] + out["glasses"] if r.get("load_average")]
    out["machine"] = {"cpu": _cpu_model(), "cpus": os.cpu_count(),
                      "load_average_1min": {"min": min(loads), "median": statistics.median(loads),
                                            "max": max(loads)} if loads else None}
    prev = previous or {}
    out["parallel"] = prev.get("parallel") or {"serial_fraction": 0.1,
                                              "source": "default (not measured)"}
    if pair_dirs:
        out["parallel"] = thread_pairs(out["runs"], pair_dirs)
    out["notes"] = prev.get("notes") or []
    if prev.get("faithful_glass_steps"):
        out["faithful_glass_steps"] = prev["faithful_glass_steps"]
    return out


# ------------------------------------------------------------------------------- the model
def _median(values: list[float], default: float) -> float:
    return statistics.median(values) if values else default


def _linear_fit(xs: list[float], ys: list[float]) -> tuple[float, float]:
    """Least squares y = a + b x (b >= 0); a single point gives a = 0."""
    if len(set(xs)) < 2:
        return 0.0, (sum(ys) / sum(xs)) if sum(xs) else 0.0
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    b = max(b, 0.0)
    return max(my - b * mx, 0.0), b


@dataclass
class Cost:
    """Predicted cost of one job."""
    stage: str
    label: str
    particles: int
    steps: int
    updates: float
    core_seconds: float        # one-thread CPU seconds (the work)
    threads: int
    mem_mb: float              # predicted peak RSS
    needs: list[str] = field(default_factory=list)   # labels of jobs that must finish first

    def wall(self, threads: int, model: "CostModel") -> float:
        return self.core_seconds / (threads * model.efficiency(threads) * model.speed)


class CostModel:
    """Predictions from a calibration (see the module doc)."""

    def __init__(self, calib: dict[str, Any], path: str = "calibration"):
        self.path = path
        self.runs = list(calib.get("runs") or [])
        self.glasses = list(calib.get("glasses") or [])
        self.python = list(calib.get("python_jobs") or [])
        self.step_counts = list(calib.get("step_counts") or [])
        # Step counts of faithful relaxations measured from partial runs (bench/cost_model.md).
        self.faithful_steps = list(calib.get("faithful_glass_steps") or [])
        if not self.runs:
            raise CostError(f"{path}: runs: no calibration runs")
        try:
            self.serial_fraction = float(calib["parallel"]["serial_fraction"])
        except (KeyError, TypeError, ValueError) as exc:
            raise CostError(f"{path}: parallel.serial_fraction: missing or not a number") from exc
        if not 0.0 <= self.serial_fraction < 1.0:
            raise CostError(f"{path}: parallel.serial_fraction: must be in [0, 1), got {self.serial_fraction}")
        # Speed of the machine the plan is for relative to the calibration runs' CPU seconds
        # (these were measured under load, where a CPU second does less work).
        self.speed = float(calib["parallel"].get("speed", 1.0))
        if self.speed <= 0:
            raise CostError(f"{path}: parallel.speed: must be > 0, got {self.speed}")
        self.times = _test_times()
        self._alpha = {t: self._fit_alpha(t) for t in TESTS}
        self._mem = {}
        for scheme in {r["scheme"] for r in self.runs + self.glasses}:
            pts = [r for r in self.runs + self.glasses if r["scheme"] == scheme]
            self._mem[scheme] = _linear_fit([r["particles"] for r in pts],
                                            [r["peak_memory_mb"] for r in pts])
        self._py = _linear_fit([p["particles"] for p in self.python] or [1],
                               [p["seconds"] for p in self.python] or [5.0])
        self._py_mem = _linear_fit([p["particles"] for p in self.python] or [1],
                                   [p["rss_mb"] for p in self.python] or [200.0])

    @classmethod
    def load(cls, path: str | Path = CALIBRATION) -> "CostModel":
        return cls(_read_json(Path(path)), str(path))

    # ---- helpers
    def efficiency(self, threads: int) -> float:
        return 1.0 / (1.0 + self.serial_fraction * (max(int(threads), 1) - 1))

    def _points(self, test: str, scheme: str | None = None, kernel: str | None = None) -> list[dict]:
        return [r for r in self.runs if r["test"] == test and (scheme is None or r["scheme"] == scheme)
                and (kernel is None or r["kernel"] == kernel)]

    def _steps_known(self, test: str, scheme: str, kernel: str) -> dict[int, int]:
        """N -> steps of (test, scheme, kernel): calibration runs, then `step_counts`."""
        known = {r["n"]: r["steps"] for r in self.step_counts
                 if (r["test"], r["scheme"], r["kernel"]) == (test, scheme, kernel)}
        known.update({r["n"]: r["steps"] for r in self._points(test, scheme, kernel)})
        return known

    def _exponents(self, test: str, scheme: str | None = None) -> list[float]:
        """Exponents alpha of steps ~ N^alpha between consecutive known N of (test, scheme)."""
        keys = {(r["scheme"], r["kernel"]) for r in self._points(test) + [
            c for c in self.step_counts if c["test"] == test]}
        alphas = []
        for s, k in keys:
            if scheme is not None and s != scheme:
                continue
            known = sorted(self._steps_known(test, s, k).items())
            alphas += [math.log(b / a) / math.log(m / n) for (n, a), (m, b) in zip(known, known[1:])]
        return alphas

    def _fit_alpha(self, test: str) -> float:
        """Median exponent of steps ~ N^alpha over the (scheme, kernel)s known at two N."""
        return _median(self._exponents(test), 1.0)

    def _kernel_ratio(self, kernel: str, quantity: str) -> float:
        """Median ratio of ``quantity`` (throughput or steps) of ``kernel`` to the reference kernel
        over the (test, scheme, N) calibrated with both."""
        if kernel == REFERENCE_KERNEL:
            return 1.0
        ratios = []
        for r in self.runs:
            if r["kernel"] != kernel:
                continue
            ref = [q for q in self._points(r["test"], r["scheme"], REFERENCE_KERNEL) if q["n"] == r["n"]]
            if ref:
                ratios.append(self._quantity(r, quantity) / self._quantity(ref[0], quantity))
        return _median(ratios, 1.0)

    @staticmethod
    def _quantity(r: dict, quantity: str) -> float:
        return r["updates"] / r["core_seconds"] if quantity == "throughput" else r["steps"]

    def _reference(self, test: str, scheme: str, kernel: str, n: int) -> tuple[dict, float, float]:
        """The calibration point closest in N for (test, scheme), the kernel's throughput and steps
        factors (1 if the point has the kernel)."""
        pts = self._points(test, scheme, kernel)
        kt = ks = 1.0
        if not pts:
            pts = self._points(test, scheme, REFERENCE_KERNEL) or self._points(test, scheme)
            if not pts:
                return self._borrowed(test, scheme, n), 1.0, 1.0
            kt = self._kernel_ratio(kernel, "throughput") / self._kernel_ratio(pts[0]["kernel"], "throughput")
            ks = self._kernel_ratio(kernel, "steps") / self._kernel_ratio(pts[0]["kernel"], "steps")
        best = min(pts, key=lambda r: (abs(math.log(n / r["n"])), -r["n"]))
        return best, kt, ks

    def _borrowed(self, test: str, scheme: str, n: int) -> dict:
        """A stand-in calibration point of a (test, scheme) never run: the scheme's throughput on
        the other tests times the test's throughput ratio to them in the schemes run on both,
        the median active fraction of the schemes run on the test (at their N nearest n)."""
        donors = {r["scheme"] for r in self._points(test, kernel=REFERENCE_KERNEL)} - {scheme}
        ratios = []
        for other in {r["test"] for r in self.runs if r["scheme"] == scheme} - {test}:
            ours = self._points(other, scheme, REFERENCE_KERNEL)
            for d in donors:
                there, here = self._points(other, d, REFERENCE_KERNEL), self._points(test, d, REFERENCE_KERNEL)
                if ours and there and here:
                    tp = lambda pts: statistics.median(self._quantity(r, "throughput") for r in pts)
                    ratios.append(tp(ours) * tp(here) / tp(there))
        if not ratios:
            raise CostError(f"{self.path}: runs: no calibration run of {test} with {scheme}, "
                            "nor of it on another test next to a scheme run on both")
        near = [min(self._points(test, d, REFERENCE_KERNEL), key=lambda r: abs(math.log(n / r["n"])))
                for d in donors]
        active = statistics.median(r["updates"] / (r["steps"] * r["particles"]) for r in near)
        m = min((r["n"] for r in near), key=lambda k: abs(math.log(n / k)))
        particles = self.particles(test, m)
        steps = self._steps_known(test, scheme, REFERENCE_KERNEL).get(m) or int(
            statistics.median(r["steps"] for r in near))
        updates = active * steps * particles
        return dict(test=test, scheme=scheme, kernel=REFERENCE_KERNEL, n=m, particles=particles,
                    steps=steps, updates=updates, core_seconds=updates / statistics.median(ratios),
                    borrowed=True)

    def _throughput_trend(self, test: str, n_ref: int, n: int) -> float:
        """Throughput(n) / throughput(n_ref): the median over the (scheme, kernel)s of ``test``
        calibrated at both N (at the calibrated N nearest n), else over every test's; 1 if none."""
        if n == n_ref:
            return 1.0
        for tests in ([test], list(TESTS)):
            ratios = []
            for t in tests:
                for key in {(r["scheme"], r["kernel"]) for r in self._points(t)}:
                    by_n = {r["n"]: r for r in self._points(t, *key)}
                    if n_ref not in by_n:
                        continue
                    side = [m for m in by_n if (m > n_ref if n > n_ref else m < n_ref)]
                    if side:
                        far = by_n[min(side, key=lambda m: abs(math.log(n / m)))]
                        ratios.append(self._quantity(far, "throughput")
                                      / self._quantity(by_n[n_ref], "throughput"))
            if ratios:
                return statistics.median(ratios)
        return 1.0

    # ---- engine runs
    def particles(self, test: str, n: int) -> int:
        ratios = [r["particles"] / r["n"] ** 3 for r in self._points(test)]
        if not ratios:
            raise CostError(f"{self.path}: runs: no calibration run of {test}")
        return int(round(_median(ratios, 1.0) * n**3))

    def steps(self, test: str, scheme: str, kernel: str, n: int) -> int:
        """Known (a calibration run or `step_counts`), else scaled from the nearest known N of
        the scheme with its own exponent (the test's median if it is known at one N only), at
        least N^1 beyond the largest known N, and at least the time bins' floor."""
        ref, _, ks = self._reference(test, scheme, kernel, n)
        known = self._steps_known(test, scheme, kernel) or self._steps_known(test, scheme, ref["kernel"])
        if n in known:
            return int(round(known[n] * (ks if not self._steps_known(test, scheme, kernel) else 1.0)))
        t_end, dt_max = self.times[test]
        floor = step_floor(t_end, dt_max)
        n_ref = min(known, key=lambda m: (abs(math.log(n / m)), -m))
        own = self._exponents(test, scheme)
        alpha = _median(own, self._alpha[test])
        if n > max(known):  # beyond every known N of the scheme: at least the CFL scaling
            alpha = max(alpha, 1.0)
        return max(floor, int(round(known[n_ref] * ks * (n / n_ref) ** alpha)))

    def run(self, test: str, scheme: str, kernel: str, n: int, threads: int = 1,
            label: str | None = None, stage: str | None = None) -> Cost:
        ref, kt, _ = self._reference(test, scheme, kernel, n)
        particles = self.particles(test, n)
        steps = self.steps(test, scheme, kernel, n)
        updates = particles * self.updates_per_particle(test, ref, steps)
        throughput = ref["updates"] / ref["core_seconds"] * kt * self._throughput_trend(test, ref["n"], n)
        return Cost(stage=stage or test, label=label or f"{test}/{scheme}/{kernel}/n{n}",
                    particles=particles, steps=steps, updates=updates,
                    core_seconds=updates / throughput, threads=threads,
                    mem_mb=self.memory_mb(scheme, particles))

    def updates_per_particle(self, test: str, ref: dict, steps: int) -> float:
        """Mean updates of a particle in a run of ``steps`` steps: every particle is updated at
        least floor = 2^ceil(log2(t_end / dt_max)) times (its time bin is at most dt_max); the
        excess over the floor, from particles on shorter bins, scales like the steps."""
        floor = step_floor(*self.times[test])
        ref_ppu = ref["updates"] / ref["particles"]
        excess = max(ref_ppu - floor, 0.0) * steps / ref["steps"]
        return min(float(steps), floor + excess)

    def memory_mb(self, scheme: str, particles: int) -> float:
        a, b = self._mem.get(scheme) or max(self._mem.values(), key=lambda ab: ab[1])
        return a + b * particles

    # ---- glasses
    def _glass_points(self, mode: str) -> list[dict]:
        return [g for g in self.glasses if g["mode"] == mode]

    def _fast_dt(self, n: int) -> float:
        """Time step of a glass relaxation of an n^3 grid (from the fast glasses: CFL ~ 1/n)."""
        pts = self._glass_points("fast")
        if not pts:
            raise CostError(f"{self.path}: glasses: no fast glass calibration run")
        ref = min(pts, key=lambda g: (abs(math.log(n / g["n"])), -g["n"]))
        dt = fast_glass_end_time(ref["n"]) / ref["steps"]
        return dt if ref["n"] == n else dt * ref["n"] / n

    def _glass_throughput(self, scheme: str, kernel: str, n: int) -> tuple[float, float]:
        """Particle updates per core-second and per (step x particle) of a glass relaxation."""
        pts = self.glasses
        if not pts:
            raise CostError(f"{self.path}: glasses: no glass calibration run")
        ref = min(pts, key=lambda g: (g["kernel"] != kernel, g["scheme"] != scheme,
                                      abs(math.log(n / g["n"])), -g["n"]))
        tp = ref["updates"] / ref["core_seconds"]
        active = ref["updates"] / (ref["steps"] * ref["particles"])
        if ref["kernel"] != kernel:
            tp *= self._kernel_ratio(kernel, "throughput") / self._kernel_ratio(ref["kernel"], "throughput")
        if scheme != ref["scheme"]:  # scaled by the schemes' throughput ratio on Gresho
            ours = self.run(GLASS_REFERENCE_TEST, scheme, kernel, 16)
            theirs = self.run(GLASS_REFERENCE_TEST, ref["scheme"], kernel, 16)
            tp *= (ours.updates / ours.core_seconds) / (theirs.updates / theirs.core_seconds)
        return tp, active

    def glass(self, scheme: str, kernel: str, n: int, mode: str, threads: int = 1,
              end_crossings: float | None = None, label: str | None = None) -> Cost:
        """A relaxation of an n^3 grid (or tiled glass): mode fast (``end_crossings`` t_x) or
        faithful (t = 100)."""
        particles = n**3
        measured = [g for g in self._glass_points(mode) if g["n"] == n and g["scheme"] == scheme
                    and g["kernel"] == kernel and end_crossings is None]
        if measured:
            steps = measured[0]["steps"]
        elif mode == "fast":
            steps = max(1, int(round(fast_glass_end_time(n, end_crossings) / self._fast_dt(n))))
        elif mode == "faithful":
            t_end, dt_max = self.times["faithful"]
            known = {g["n"]: g["steps"] for g in self.faithful_steps}
            known.update({g["n"]: g["steps"] for g in self._glass_points("faithful")})
            if n in known:
                steps = known[n]
            elif known:  # the step of the largest known N, ~1/N beyond it, in power-of-2 bins
                n_ref = max(known)
                steps = 2 ** math.ceil(math.log2(known[n_ref] * max(n / n_ref, 1.0)))
            else:
                steps = int(round(t_end / min(dt_max, self._fast_dt(n))))
            steps = max(step_floor(t_end, dt_max), steps)
        else:
            raise CostError(f"glass mode must be fast or faithful, got {mode!r}")
        throughput, active = self._glass_throughput(scheme, kernel, n)
        updates = active * steps * particles
        return Cost(stage=GLASS, label=label or f"glass/{scheme}/{kernel}/n{n}/{mode}",
                    particles=particles, steps=steps, updates=updates,
                    core_seconds=updates / throughput,
                    threads=threads, mem_mb=self.memory_mb(scheme, particles))

    # ---- python jobs
    def python_job(self, particles: int, label: str, stage: str, needs: list[str] | None = None) -> Cost:
        a, b = self._py
        ma, mb = self._py_mem
        return Cost(stage=stage, label=label, particles=particles, steps=0, updates=0.0,
                    core_seconds=a + b * particles, threads=1, mem_mb=ma + mb * particles,
                    needs=needs or [])

    # ---- requests (pipelines/resources.smk)
    def request_mem_mb(self, cost: Cost) -> int:
        return int(math.ceil((MEM_FACTOR * cost.mem_mb + MEM_SLACK_MB) / 64.0) * 64)

    def request_runtime_min(self, cost: Cost, threads: int) -> int:
        return int(math.ceil(RUNTIME_FACTOR * cost.wall(threads, self) / 60.0 + RUNTIME_SLACK_MIN))


if __name__ == "__main__":
    import sys

    from pipelines.cost_plan import main   # the command line (calibrate, plan) lives next door
    sys.exit(main(sys.argv[1:]))
