# Threads, memory and run time of every rule, from the cost model (pipelines/cost_model.py,
# calibrated in configs/cost_calibration.json; `bash scripts/plan.sh` prints the same predictions).
#
# threads: `threads`, or with `threads_by_n` (config: label side -> threads, e.g. {64: 16, 128: 64})
#   the entry of the largest side <= the job's particles^(1/3), so a 128^3 glass asks a whole node.
#   Snakemake caps threads at --cores, so `--cores 2` runs exactly as before.
# resources: mem_mb = 1.5 x the predicted peak RSS + 256 MB; runtime (minutes) = 2 x the predicted
#   wall time on those threads + 5. Locally Snakemake only checks them against --resources; a
#   cluster profile submits them.

import sys as _sys
from types import SimpleNamespace as _NS

from pipelines.cost_model import RUNTIME_SLACK_MIN, Cost, CostError, CostModel
from pipelines.cost_plan import StudyPlan, threads_for, tile_spec

COST_CALIBRATION = _repo_path(CFG.get("cost_calibration") or "configs/cost_calibration.json")
TILE = tile_spec(CFG)
_COST_WARNED = set()
# A job the calibration cannot price (a scheme or test it never ran, or no calibration file) gets
# these requests and the config's `threads`.
FALLBACK = {"mem_mb": 4096, "runtime": 24 * 60}
try:
    COST = CostModel.load(COST_CALIBRATION)
except CostError as _exc:
    COST = None
    print(f"resources: {_exc}; every job requests {FALLBACK}", file=_sys.stderr)


def _priced(key, make):
    """The Cost of ``make()``, or None (with one warning) if the calibration cannot price it."""
    if COST is None:
        return None
    try:
        return make()
    except CostError as exc:
        if key not in _COST_WARNED:
            _COST_WARNED.add(key)
            print(f"resources: {key}: {exc}; requesting {FALLBACK}", file=_sys.stderr)
        return None


def _run_cost(w):
    return _priced(("run", w.test, w.scheme, w.kernel),
                   lambda: COST.run(w.test, w.scheme, w.kernel, int(w.n)))


def _glass_cost(w):
    return _priced(("glass", w.scheme, w.kernel),
                   lambda: COST.glass(w.scheme, w.kernel, int(w.n), CFG["glass"]["mode"],
                                      end_crossings=CFG["glass"].get("end_crossings")
                                      if CFG["glass"]["mode"] == "fast" else None))


def _tile_relax_cost(w):
    return _priced(("tile", w.scheme, w.kernel),
                   lambda: COST.glass(w.scheme, w.kernel, int(w.n), "fast",
                                      end_crossings=(TILE or {}).get("relax_crossings") or 1.0))


def engine_threads(cost_of):
    """threads: input function of an engine rule."""
    def threads(w):
        cost = cost_of(w)
        return threads_for(CFG, cost.particles if cost else int(w.n) ** 3)
    return threads


def engine_mem_mb(cost_of):
    def mem_mb(w):
        cost = cost_of(w)
        return COST.request_mem_mb(cost) if cost else FALLBACK["mem_mb"]
    return mem_mb


def engine_runtime(cost_of):
    def runtime(w, threads):
        cost = cost_of(w)
        return COST.request_runtime_min(cost, threads) if cost else FALLBACK["runtime"]
    return runtime


def engine_mem_for(scheme, particles):
    """mem_mb of an engine run of ``scheme`` on ``particles`` (no step prediction needed)."""
    if COST is None:
        return FALLBACK["mem_mb"]
    try:
        peak = COST.memory_mb(scheme, particles)
    except (CostError, ValueError):
        return FALLBACK["mem_mb"]
    return COST.request_mem_mb(Cost("stress", "run", particles, 0, 0.0, 0.0, 1, peak))


def python_mem_mb(particles_of):
    """mem_mb of a Python job (grid, ICs, scores, figures) handling particles_of(w) particles."""
    def mem_mb(w):
        if COST is None:
            return FALLBACK["mem_mb"]
        return COST.request_mem_mb(COST.python_job(particles_of(w), "job", "python"))
    return mem_mb


def python_runtime(particles_of):
    def runtime(w):
        if COST is None:
            return FALLBACK["runtime"]
        return COST.request_runtime_min(COST.python_job(particles_of(w), "job", "python"), 1)
    return runtime


def _particles_of_run(w):
    if COST is None:
        return int(w.n) ** 3
    try:
        return COST.particles(w.test, int(w.n))
    except CostError:
        return int(w.n) ** 3


def run_particles(w):
    return _particles_of_run(w)


def glass_particles(w):
    return int(w.n) ** 3


def largest_run_particles(w=None):
    """Particles of the study's largest run (a figure reads the runs of one test)."""
    return max((_particles_of_run(_NS(**r)) for r in RUNS), default=1)


def all_run_particles(w=None):
    """Particles of every run together (the report reads every score)."""
    return sum(_particles_of_run(_NS(**r)) for r in RUNS) or 1
