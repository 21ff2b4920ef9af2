"""`ics glass-params` and `ics glass-extract`: relaxing a lattice into a glass (docs/physics.md 5.1).

Two relaxation modes:
- faithful: docs/physics.md 5.1 exactly (t_end = 100, dt_max = 1e-2, C_CFL = 0.1, eta = 1.2348,
  no limiter, periodic), kinetic energy recorded in statistics.txt.
- fast: the same dynamics with a two-stage velocity damping v *= exp(-dt/tau) each kick
  and a shorter end time: a long tau_1 (engine key Relaxation.damping_time) lets the lattice
  instability grow and the particles wander off the lattice, then, for the last stretch of
  the run, a short tau_2 (Relaxation.quench_damping_time, from Relaxation.quench_start_time)
  quenches the remaining motion. Times are given in units of the sound-crossing time of one
  particle spacing, t_x = dx / c_s with dx = N^(-1/3) and c_s = sqrt(gamma P / rho) of the
  glass gas; t_end is capped at t_end(faithful)/10 (with the default end time the cap acts
  for N < 16, where dt_max sets the step); the quench covers the last quench-crossings t_x
  before t_end.
"""
from __future__ import annotations

import math
import os

import numpy as np

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, read_particles, sequential_ids, wrap_positions
from .params import Params, build_params

FAITHFUL_T_END = 100.0
GLASS_DT_MAX = 1e-2
GLASS_DT_MIN = 1e-8
FAITHFUL_STATS_DT = 0.1

#: Fast mode, in units of the spacing crossing time t_x (measured, see ics/README.md):
#: tau_1 (from t = 0), tau_2 (the quench; 0 = none) and the quench length (before t_end).
FAST_DAMPING_CROSSINGS = 60.0
FAST_QUENCH_DAMPING_CROSSINGS = 0.5
FAST_QUENCH_CROSSINGS = 40.0
FAST_END_CROSSINGS = 146.0
#: Upper bound of the fast end time as a fraction of the faithful end time.
FAST_MAX_FRACTION = 0.1
#: Number of statistics rows in the fast mode.
FAST_STATS_ROWS = 200


def crossing_time(grid: ParticleSet) -> float:
    """Sound-crossing time dx / c_s (time units) of one mean particle spacing of ``grid``."""
    volume = float(np.prod(grid.box))
    dx = (volume / grid.n) ** (1.0 / 3.0)
    rho = float(grid.mass.sum()) / volume
    pressure = (GAMMA - 1.0) * rho * float(np.mean(grid.u))
    if pressure <= 0:
        raise ICError("the grid has zero pressure; cannot define a sound-crossing time")
    return dx / math.sqrt(GAMMA * pressure / rho)


def glass_params(
    *,
    grid_path: str,
    params_path: str,
    mode: str,
    scheme: str,
    kernel: str,
    output_dir: str,
    damping_crossings: float = FAST_DAMPING_CROSSINGS,
    end_crossings: float = FAST_END_CROSSINGS,
    quench_damping_crossings: float = FAST_QUENCH_DAMPING_CROSSINGS,
    quench_crossings: float = FAST_QUENCH_CROSSINGS,
) -> Params:
    """Parameter sections that relax the lattice in ``grid_path`` in the given ``mode``."""
    grid = read_particles(grid_path)
    common = dict(params_path=params_path, ic_path=grid_path, scheme=scheme, kernel=kernel,
                  basename="glass", output_dir=output_dir, dt_min=GLASS_DT_MIN,
                  dt_max=GLASS_DT_MAX, limiter=False, periodic=True, output_list=())
    if mode == "faithful":
        return build_params(time_end=FAITHFUL_T_END, stats_dt=FAITHFUL_STATS_DT, **common)
    if mode == "fast":
        if damping_crossings <= 0 or end_crossings <= 0:
            raise ICError("fast mode needs positive damping and end times")
        if quench_damping_crossings < 0 or quench_crossings < 0:
            raise ICError("fast mode needs non-negative quench damping and quench times")
        t_x = crossing_time(grid)
        # Capped at a tenth of the faithful run: at N <= 16 dt_max, not the CFL, sets the step
        # (146 t_x = 9.996 at N = 16: 1024 steps of t_end/1024 <= dt_max).
        t_end = min(end_crossings * t_x, FAST_MAX_FRACTION * FAITHFUL_T_END)
        params = build_params(time_end=t_end, stats_dt=t_end / FAST_STATS_ROWS,
                              damping_time=damping_crossings * t_x, **common)
        if quench_damping_crossings > 0 and quench_crossings > 0:
            params["Relaxation"]["quench_damping_time"] = quench_damping_crossings * t_x
            params["Relaxation"]["quench_start_time"] = max(0.0, t_end - quench_crossings * t_x)
        return params
    raise ICError(f"--mode must be faithful or fast, got {mode!r}")


def extract_glass(snapshot_path: str | os.PathLike[str]) -> ParticleSet:
    """The glass of a relaxed snapshot: its positions (wrapped into the box), h, velocities,
    masses and internal energies; IDs kept if they are 1..N, else renumbered 1..N (in
    ID order)."""
    snap = read_particles(snapshot_path)
    order = np.argsort(snap.ids, kind="stable")
    ids = snap.ids[order]
    if not np.array_equal(ids, sequential_ids(snap.n)):
        ids = sequential_ids(snap.n)
    return ParticleSet(box=snap.box, pos=wrap_positions(snap.pos[order], snap.box),
                       vel=snap.vel[order], mass=snap.mass[order], h=snap.h[order],
                       u=snap.u[order], ids=ids)
