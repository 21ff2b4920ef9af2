"""`ics glass-params` and `ics glass-extract`: relaxing a lattice into a glass (PHYSICS.md 5.1).

Two relaxation modes:
- faithful: PHYSICS.md 5.1 exactly (t_end = 100, dt_max = 1e-2, C_CFL = 0.1, eta = 1.2348,
  no limiter, periodic), kinetic energy recorded in statistics.txt.
- fast: the same dynamics with velocity damping v *= exp(-dt/tau) each kick
  (engine key Relaxation.damping_time = tau), and a shorter end time. tau and t_end are
  given in units of the sound-crossing time of one particle spacing, t_x = dx / c_s with
  dx = N^(-1/3) and c_s = sqrt(gamma P / rho) of the glass gas; t_end is capped at
  t_end(faithful)/10 (this cap only acts for N <= 8, where dt_max sets the step).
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

#: Fast mode, in units of the spacing crossing time t_x (measured, see ics/README.md).
FAST_DAMPING_CROSSINGS = 10.0
FAST_END_CROSSINGS = 150.0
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
        t_x = crossing_time(grid)
        # Capped at a tenth of the faithful run: at N <= 8 dt_max, not the CFL, sets the step.
        t_end = min(end_crossings * t_x, FAST_MAX_FRACTION * FAITHFUL_T_END)
        return build_params(time_end=t_end, stats_dt=t_end / FAST_STATS_ROWS,
                            damping_time=damping_crossings * t_x, **common)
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
