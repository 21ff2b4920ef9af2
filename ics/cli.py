"""Command line of the IC tools: ``/usr/bin/python3 -m ics <subcommand> ...``.

Every product sub-command writes an HDF5 IC (``--out-ic``) and the matching engine
parameter file (``--out-params``); bad arguments print one line and exit with status 1.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from toolbox.cli import OneLineParser, non_negative_float, positive_float, positive_int
from toolbox.engine import schemes

from . import DEFAULT_ETA, KERNELS, ICError, __version__
from . import evrard, glass, gresho, sedov, sod, stress_cli
from .grid import make_grid
from .hdf5_ic import write_ic
from .params import build_params, check_scheme_kernel, write_params
from .quality import glass_quality
from .tiled_glass import tile_glass_file


def _add_engine_options(p: argparse.ArgumentParser, out_ic: bool = True,
                        params_required: bool = True) -> None:
    """Options shared by the products: scheme, kernel, eta, output files and directory."""
    if out_ic:
        p.add_argument("--out-ic", required=True, help="HDF5 IC file to write")
    p.add_argument("--out-params", required=params_required,
                   help="engine parameter file (YAML) to write")
    p.add_argument("--scheme", default="pu", choices=schemes(), help="Scheme.name (default pu)")
    p.add_argument("--kernel", default="wendland-c2", choices=KERNELS,
                   help="Scheme.kernel (default wendland-c2)")
    p.add_argument("--eta", type=positive_float, default=DEFAULT_ETA, help="SPH.resolution_eta (default 1.2348)")
    p.add_argument("--output-dir", default="out",
                   help="Snapshots.output_dir, written verbatim; a relative one is relative to "
                        "the parameter file's directory (default out)")


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with one sub-parser per product."""
    parser = OneLineParser(prog="ics", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"ics {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    p = sub.add_parser("grid", help="jittered N^3 lattice to relax into a glass (docs/physics.md 5.1)")
    p.add_argument("--n", type=positive_int, required=True, help="particles per side")
    p.add_argument("--jitter", type=non_negative_float, default=1e-3, help="displacement / dx per axis (1e-3)")
    p.add_argument("--seed", type=int, default=0, help="RNG seed of the jitter (0)")
    _add_engine_options(p, params_required=False)

    p = sub.add_parser("glass-params", help="engine parameters relaxing a grid into a glass")
    p.add_argument("--grid", required=True, help="grid IC written by `ics grid`")
    p.add_argument("--mode", required=True, choices=("faithful", "fast"))
    p.add_argument("--damping-crossings", type=float, default=glass.FAST_DAMPING_CROSSINGS,
                   help="fast mode: damping time in spacing crossing times")
    p.add_argument("--end-crossings", type=float, default=glass.FAST_END_CROSSINGS,
                   help="fast mode: end time in spacing crossing times")
    p.add_argument("--quench-damping-crossings", type=float,
                   default=glass.FAST_QUENCH_DAMPING_CROSSINGS,
                   help="fast mode: damping time of the final quench in crossing times (0: none)")
    p.add_argument("--quench-crossings", type=float, default=glass.FAST_QUENCH_CROSSINGS,
                   help="fast mode: length of the final quench (before the end) in crossing times")
    _add_engine_options(p, out_ic=False)

    p = sub.add_parser("glass-extract", help="glass file from a relaxed snapshot")
    p.add_argument("--snapshot", required=True)
    p.add_argument("--out", required=True)

    p = sub.add_parser("glass-tile", help="(kM)^3 glass from k^3 copies of a periodic M^3 glass")
    p.add_argument("--glass", required=True, help="relaxed periodic M^3 glass")
    p.add_argument("--copies", type=positive_int, required=True, help="k: copies per axis")
    p.add_argument("--n", type=positive_int, help="expected k*M (checked)")
    p.add_argument("--out", required=True)

    p = sub.add_parser("glass-quality", help="JSON: SPH density scatter, residual kinetic energy")
    p.add_argument("--glass", required=True)
    p.add_argument("--kernel", default="wendland-c2", help="kernel of the density (wendland-c2)")

    p = sub.add_parser("sedov", help="Sedov-Taylor blast (docs/physics.md 5.2)")
    p.add_argument("--glass", required=True, help="N^3 glass in the unit box")
    p.add_argument("--n", type=positive_int, required=True)
    p.add_argument("--energy", type=positive_float, default=sedov.E0, help="blast energy E0 (1)")
    p.add_argument("--p0", type=positive_float, default=sedov.P0, help="background pressure (1e-6)")
    p.add_argument("--t-end", type=positive_float, default=sedov.T_END, help="end time (0.05)")
    _add_engine_options(p)

    p = sub.add_parser("gresho", help="Gresho-Chan vortex (docs/physics.md 5.3)")
    p.add_argument("--glass", required=True, help="N^3 glass in the unit box")
    p.add_argument("--n", type=positive_int, required=True)
    _add_engine_options(p)

    p = sub.add_parser("sod", help="Sod shock tube, resolution label N (docs/physics.md 5.5)")
    p.add_argument("--glass-high", required=True, help="(2N)^3 glass (left)")
    p.add_argument("--glass-low", required=True, help="N^3 glass (right)")
    p.add_argument("--n", type=positive_int, required=True)
    p.add_argument("--zero-velocities", action="store_true",
                   help="v = 0 (SWIFT's example) instead of glass velocities / 2")
    p.add_argument("--p-left", type=positive_float, default=sod.P_L, help="left pressure (1)")
    p.add_argument("--p-right", type=positive_float, default=sod.P_R, help="right pressure (0.1)")
    p.add_argument("--t-end", type=positive_float, default=sod.T_END, help="end time (0.2)")
    _add_engine_options(p)

    p = sub.add_parser("evrard", help="Evrard collapse (docs/physics.md 5.4)")
    p.add_argument("--n", type=positive_int, required=True, help="N = n^3 particles")
    p.add_argument("--seed", type=int, default=evrard.DEFAULT_SEED)
    _add_engine_options(p)
    stress_cli.add_parsers(sub, _add_engine_options)
    return parser


def _engine(args: argparse.Namespace, **kw: object) -> dict:
    """Parameter sections for ``args`` (scheme, kernel, eta, paths) plus the test's ``kw``."""
    return build_params(params_path=args.out_params, ic_path=args.out_ic, scheme=args.scheme,
                        kernel=args.kernel, eta=args.eta, output_dir=args.output_dir, **kw)


def run(args: argparse.Namespace) -> None:
    """Execute one parsed sub-command."""
    cmd = args.command
    if cmd in ("grid", "sedov", "gresho", "sod", "evrard", "glass-params") + stress_cli.COMMANDS:
        check_scheme_kernel(args.scheme, args.kernel)
        if args.eta <= 0:
            raise ICError(f"--eta must be > 0, got {args.eta}")
    if cmd == "grid":
        ps = make_grid(args.n, args.jitter, args.seed)
        params = None
        if args.out_params:
            # The faithful relaxation of this grid (same as `glass-params --mode faithful`).
            params = _engine(args, basename="glass", time_end=glass.FAITHFUL_T_END,
                             dt_min=glass.GLASS_DT_MIN, dt_max=glass.GLASS_DT_MAX, limiter=False,
                             periodic=True, stats_dt=glass.FAITHFUL_STATS_DT)
        write_ic(args.out_ic, ps)
        if params:
            write_params(args.out_params, params, f"faithful glass relaxation, N={args.n}")
    elif cmd == "glass-params":
        params = glass.glass_params(grid_path=args.grid, params_path=args.out_params,
                                    mode=args.mode, scheme=args.scheme, kernel=args.kernel,
                                    output_dir=args.output_dir,
                                    damping_crossings=args.damping_crossings,
                                    end_crossings=args.end_crossings,
                                    quench_damping_crossings=args.quench_damping_crossings,
                                    quench_crossings=args.quench_crossings)
        params["SPH"]["resolution_eta"] = float(args.eta)
        write_params(args.out_params, params, f"glass relaxation ({args.mode}) of {args.grid}")
    elif cmd == "glass-extract":
        write_ic(args.out, glass.extract_glass(args.snapshot))
    elif cmd == "glass-tile":
        write_ic(args.out, tile_glass_file(args.glass, args.copies, args.n))
    elif cmd == "glass-quality":
        print(json.dumps(glass_quality(args.glass, args.kernel), indent=1))
    elif cmd == "sedov":
        ps = sedov.make_sedov(args.glass, args.n, args.energy, args.p0)
        params = _engine(args, basename="sedov", time_end=args.t_end, dt_min=sedov.DT_MIN,
                         dt_max=sedov.DT_MAX, limiter=True, periodic=True,
                         output_list=[t for t in sedov.OUTPUT_LIST if t < args.t_end],
                         stats_dt=min(sedov.STATS_DT, args.t_end / 50))
        write_ic(args.out_ic, ps)
        write_params(args.out_params, params, f"Sedov blast, N={args.n}")
    elif cmd == "gresho":
        ps = gresho.make_gresho(args.glass, args.n)
        params = _engine(args, basename="gresho", time_end=gresho.T_END, dt_min=gresho.DT_MIN,
                         dt_max=gresho.DT_MAX, limiter=False, periodic=True,
                         output_list=gresho.OUTPUT_LIST, stats_dt=gresho.STATS_DT)
        write_ic(args.out_ic, ps)
        write_params(args.out_params, params, f"Gresho vortex, N={args.n}")
    elif cmd == "sod":
        ps = sod.make_sod(args.glass_high, args.glass_low, args.n, args.zero_velocities,
                          args.p_left, args.p_right)
        params = _engine(args, basename="sod", time_end=args.t_end, dt_min=sod.DT_MIN,
                         dt_max=sod.DT_MAX, limiter=True, periodic=True,
                         output_list=[t for t in sod.OUTPUT_LIST if t < args.t_end],
                         stats_dt=sod.STATS_DT)
        write_ic(args.out_ic, ps)
        write_params(args.out_params, params, f"Sod shock tube, label {args.n}")
    elif cmd in stress_cli.COMMANDS:
        stress_cli.run(args, _engine)
    elif cmd == "evrard":
        ps = evrard.make_evrard(args.n, args.seed)
        params = _engine(args, basename="evrard", time_end=evrard.T_END, dt_min=evrard.DT_MIN,
                         dt_max=evrard.DT_MAX, limiter=False, periodic=False,
                         output_list=evrard.OUTPUT_LIST, stats_dt=evrard.STATS_DT,
                         gravity=True, grav_constant=1.0, softening=evrard.SOFTENING,
                         h_max=evrard.H_MAX)
        write_ic(args.out_ic, ps)
        write_params(args.out_params, params, f"Evrard collapse, n={args.n}, seed={args.seed}")


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv``, run, and return the exit status (0 ok, 1 bad input)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except ValueError as exc:  # int("x") inside a type= converter
        sys.stderr.write(f"ics: error: {exc}\n")
        return 1
    try:
        run(args)
    except (ICError, OSError, ValueError, KeyError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        sys.stderr.write(f"ics: error: {message}\n")
        return 1
    return 0
