"""Command line: ``/usr/bin/python3 -m analysis <subcommand> ...`` (run from the repo root).

Sub-commands:
  score               score one run -> one JSON record
  collect-scores      JSON records -> the study's scores CSV (one row per run)
  evrard-reference    compute the 1D Evrard reference profile
  plot-profile        profile figure, one panel per snapshot (paper Figs. 2, 4, 6, 9)
  plot-glass-energy   kinetic energy of glass runs (paper Fig. 1)
  plot-convergence    L1 against particle number and wall time (paper Figs. 3, 5, 7, 8)
  exact-values        print the check values of the exact solutions
  report              study report page, PDF and scores CSV (the pipeline's last stage)
  stress-classify     one stress-suite run -> ran / failed check / wrong answer record
  stress-matrix       stress records -> matrix CSV and figure
"""

from __future__ import annotations

import argparse
import sys

from analysis import __version__
from toolbox.cli import OneLineParser, positive_float


def _collect_add(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--records", required=True, nargs="+", help="JSON score records")
    parser.add_argument("--out", required=True, help="output CSV")


def _collect_run(args: argparse.Namespace) -> int:
    from analysis.records import load_records, write_scores_csv

    records = load_records(args.records)
    write_scores_csv(args.out, records)
    print(f"collect-scores: {len(records)} runs -> {args.out}")
    return 0


def _exact_add(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time-sedov", type=positive_float, default=0.05)
    parser.add_argument("--time-sod", type=positive_float, default=0.2)


def _exact_run(args: argparse.Namespace) -> int:
    from analysis.exact.sedov import sedov_solution
    from analysis.exact.sod import script_solution, solve_riemann

    s = sedov_solution(args.time_sedov)
    print(f"sedov: q = {s.energy_integral:.6f}, r_s({s.time}) = {s.shock_radius:.5f}, "
          f"shock speed = {s.shock_speed:.4f}, post-shock rho = {s.density[-1]:.4f}, "
          f"v = {s.velocity[-1]:.4f}, P = {s.pressure[-1]:.4f}, central P = {s.pressure[0]:.4f}")
    r = solve_riemann()
    print(f"sod: p* = {r.p_star:.6f}, u* = {r.u_star:.6f}, rho*_L = {r.rho_star_left:.6f}, "
          f"rho*_R = {r.rho_star_right:.6f}, S = {r.wave_speeds()['right_head']:.6f}")
    print("sod positions t = %g: " % args.time_sod + ", ".join(
        f"{k} {v:.6f}" for k, v in r.feature_positions(args.time_sod).items()))
    sc = script_solution(args.time_sod)
    print(f"sod (paper script): p* = {sc.p_star:.6f}, shock at {sc.positions['shock']:.5f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per command."""
    from analysis import report, score, stress, stress_matrix
    from analysis.exact import evrard
    from analysis.plots import convergence, glass_energy, profile

    parser = OneLineParser(prog="python3 -m analysis", description=__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"analysis {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    commands = [
        ("score", [], "score one run", score.add_arguments, score.run_cli),
        ("collect-scores", [], "records -> scores CSV", _collect_add, _collect_run),
        ("evrard-reference", [], "1D Evrard reference", evrard.add_arguments, evrard.run_cli),
        ("plot-profile", ["profile"], "profile figure", profile.add_arguments, profile.run_cli),
        ("plot-glass-energy", ["glass-energy"], "glass kinetic energy figure",
         glass_energy.add_arguments, glass_energy.run_cli),
        ("plot-convergence", ["convergence"], "convergence figure",
         convergence.add_arguments, convergence.run_cli),
        ("exact-values", [], "print exact-solution check values", _exact_add, _exact_run),
        ("report", [], "study report page and PDF", report.add_arguments, report.run_cli),
        ("stress-classify", [], "classify one stress run", stress.add_arguments, stress.run_cli),
        ("stress-matrix", [], "stress matrix CSV and figure", stress_matrix.add_arguments,
         stress_matrix.run_cli),
    ]
    for name, aliases, help_text, add, run in commands:
        p = sub.add_parser(name, aliases=aliases, help=help_text)
        add(p)
        p.set_defaults(func=run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments and run the sub-command; exit code 1 on bad input (usage errors too)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (OSError, KeyError, ValueError) as err:
        print(f"{args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
