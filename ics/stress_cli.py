"""Sub-commands of the stress-suite scenes (stress/*.yaml): noh, blast2, kh, noisy-glass,
cold-collapse. Hard Sedov and the 10^5 tube are options of `sedov` and `sod`."""
from __future__ import annotations

import argparse
from collections.abc import Callable

from toolbox.cli import non_negative_float, positive_float, positive_int

from . import blast2, cold_collapse, kh, noh, noisy_glass
from .hdf5_ic import write_ic
from .params import write_params

COMMANDS = ("noh", "blast2", "kh", "noisy-glass", "cold-collapse")


def add_parsers(sub: argparse._SubParsersAction, add_engine_options: Callable) -> None:
    def scene(name: str, help_: str, module, n_help: str | None, jitter: bool = True) -> argparse.ArgumentParser:
        """The sub-command of one scene: --n, [--jitter,] --seed, --t-end (the scene's own), the
        engine options; the caller adds the scene's own options to the parser returned."""
        p = sub.add_parser(name, help=help_)
        p.add_argument("--n", type=positive_int, required=True, help=n_help)
        if jitter:
            p.add_argument("--jitter", type=non_negative_float, default=0.0)
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--t-end", type=positive_float, default=module.T_END)
        add_engine_options(p)
        return p

    scene("noh", "3D Noh implosion, open box (stress suite)", noh, "lattice cells over the diameter")
    p = scene("blast2", "Woodward-Colella interacting blasts, mirrored periodic tube", blast2,
              "lattice cells per unit length")
    p.add_argument("--n-cross", type=positive_int, default=6, help="cells across the tube (6)")
    p = scene("kh", "supersonic Kelvin-Helmholtz shear layer (periodic slab)", kh, "lattice cells per side")
    p.add_argument("--layers", type=positive_int, default=4, help="cells in z (4)")
    p.add_argument("--mach", type=float, default=1.5, help="shear velocity jump / sound speed")
    p.add_argument("--amplitude", type=float, default=0.05, help="seed v_y / velocity jump")
    p = scene("noisy-glass", "uniform gas at rest on a glass with position noise", noisy_glass, None, jitter=False)
    p.add_argument("--glass", required=True, help="N^3 glass in the unit box")
    p.add_argument("--noise", type=float, default=0.1, help="max displacement / dx per axis (0.1)")
    p = scene("cold-collapse", "uniform cold sphere under self-gravity, open box", cold_collapse,
              "lattice cells over the diameter")
    p.add_argument("--thermal-ratio", type=float, default=1e-3, help="E_therm / |E_pot| (1e-3)")


def run(args: argparse.Namespace, engine: Callable[..., dict]) -> None:
    """Write the IC and parameter file of one stress scene."""
    cmd = args.command

    def params_of(scene, periodic: bool, **extra) -> dict:
        # Every scene module states its own DT_MIN, DT_MAX, OUTPUT_LIST and STATS_DT.
        return engine(args, dt_min=scene.DT_MIN, dt_max=scene.DT_MAX, limiter=True, periodic=periodic,
                      output_list=_before(scene.OUTPUT_LIST, args.t_end), stats_dt=scene.STATS_DT,
                      time_end=args.t_end, basename=cmd.replace("-", "_"), **extra)

    if cmd == "noh":
        ps = noh.make_noh(args.n, args.jitter, args.seed)
        params = params_of(noh, periodic=False)
        what = f"Noh implosion, {args.n} cells over the diameter"
    elif cmd == "blast2":
        ps = blast2.make_blast2(args.n, args.n_cross, args.jitter, args.seed)
        params = params_of(blast2, periodic=True)
        what = f"two interacting blast waves, {args.n} cells per unit length"
    elif cmd == "kh":
        ps = kh.make_kh(args.n, args.layers, args.mach, args.amplitude, args.jitter, args.seed)
        params = params_of(kh, periodic=True)
        what = f"Kelvin-Helmholtz shear layer, Mach {args.mach}, {args.n}^2 x {args.layers}"
    elif cmd == "noisy-glass":
        ps = noisy_glass.make_noisy_glass(args.glass, args.n, args.noise, args.seed)
        params = params_of(noisy_glass, periodic=True)
        what = f"noisy glass, noise {args.noise} dx, N={args.n}"
    else:
        ps = cold_collapse.make_cold_collapse(args.n, args.thermal_ratio, args.jitter, args.seed)
        params = params_of(cold_collapse, periodic=False, gravity=True, grav_constant=1.0,
                           softening=cold_collapse.SOFTENING, h_max=cold_collapse.H_MAX)
        what = f"cold collapse, {args.n} cells over the diameter"
    write_ic(args.out_ic, ps)
    write_params(args.out_params, params, what)


def _before(times: tuple[float, ...], t_end: float) -> list[float]:
    return [t for t in times if t < t_end]
