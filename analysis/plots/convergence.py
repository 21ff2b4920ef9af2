"""Convergence figure (paper Figs. 3, 5, 7, 8): L1 against particle number and wall time.

One row per region (Sod: rarefaction, contact, shock, and the whole tube), two columns:
L1 against the number of particles and against the run's wall-clock seconds, log-log,
with a least-squares straight line in log space per scheme (its slope is in the legend).
The fiducial resolution (n = 32; Sod label 16) is drawn as a star.  Input: JSON score
records and/or a scores CSV.  Sub-command
``plot-convergence --scores F ... --out PREFIX [--test T] [--kernel K] [--region R ...]``.
"""

from __future__ import annotations

import argparse
import math
from collections import defaultdict

import numpy as np

from analysis.plots import style
from analysis.records import ScoreRow, load_rows
from analysis.report import loglog_fit

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation  # noqa: E402
from toolbox.cli import positive_int

FIDUCIAL = {"sedov": 32, "gresho": 32, "evrard": 32, "sod": 16}
REGION_TITLES = {
    "shell": "", "annulus": "", "rarefaction": "Rarefaction", "contact": "Contact",
    "shock": "Shock", "tube": "Whole tube",
}
QUANTITY = {"sedov": "P", "gresho": r"v_\phi", "evrard": "P", "sod": "P"}


def _series(rows: list[ScoreRow], by_kernel: bool) -> dict[tuple[str, str], list[ScoreRow]]:
    out: dict[tuple[str, str], list[ScoreRow]] = defaultdict(list)
    for r in rows:
        out[(r.scheme, r.kernel if by_kernel else "")].append(r)
    order = list(style.SCHEME_COLOURS)  # the paper's order: DU, DA, PU, ANARCHY, MFM, MFV

    def key(item: tuple[tuple[str, str], list[ScoreRow]]) -> tuple[int, str, str]:
        (scheme, kern), _ = item
        label = style.scheme_label(scheme)
        return (order.index(label) if label in order else len(order), scheme, kern)

    return dict(sorted(out.items(), key=key))


def plot_convergence(
    rows: list[ScoreRow],
    out_prefix: str,
    test: str | None = None,
    kernel: str | None = None,
    regions: list[str] | None = None,
    muted: list[str] | None = None,
    fiducial: int | None = None,
) -> list[str]:
    """Make the convergence figure from score rows; return the files written."""
    style.apply_style()
    if test:
        rows = [r for r in rows if r.test == test]
    if kernel:
        rows = [r for r in rows if r.kernel == kernel]
    rows = [r for r in rows if math.isfinite(r.l1) and r.l1 > 0]
    if not rows:
        raise ValueError("no finite L1 values to plot (check --test/--kernel)")
    tests = sorted({r.test for r in rows})
    if len(tests) > 1:
        raise ValueError(f"records of several tests {tests}; choose one with --test")
    test = tests[0]
    fid = fiducial if fiducial is not None else FIDUCIAL.get(test)
    present = list(dict.fromkeys(r.region for r in rows))
    regions = [g for g in (regions or present) if g in present]
    by_kernel = len({r.kernel for r in rows}) > 1
    muted_set = {m.lower() for m in (muted or [])}
    nrows = len(regions)
    fig, axs = plt.subplots(nrows, 2, figsize=(style.COLUMN_WIDTH, 1.55 * nrows + 0.75),
                            sharey="row", squeeze=False)
    handles: dict[str, object] = {}
    for i, region in enumerate(regions):
        region_rows = [r for r in rows if r.region == region]
        for k, ((scheme, kern), series) in enumerate(_series(region_rows, by_kernel).items()):
            colour = style.scheme_colour(scheme, k)
            is_muted = scheme.lower() in muted_set
            alpha = 0.35 if is_muted else 1.0
            base = style.scheme_label(scheme) + (f", {style.kernel_label(kern)}" if kern else "")
            slopes = []
            for j, xkey in enumerate(("particle_number", "wall_seconds")):
                ax = axs[i][j]
                pts = [(getattr(r, xkey), r.l1, r.n) for r in series if getattr(r, xkey)]
                if not pts:
                    slopes.append(None)
                    continue
                x = np.array([p[0] for p in pts], dtype=float)
                y = np.array([p[1] for p in pts], dtype=float)
                n = np.array([p[2] for p in pts])
                order = np.argsort(x)
                x, y, n = x[order], y[order], n[order]
                ax.plot(x, y, "o", ms=2.5, color=colour, alpha=alpha, mec="none")
                star = n == fid
                if np.any(star):
                    ax.plot(x[star], y[star], "*", ms=6, color=colour, alpha=alpha, mec="k", mew=0.3)
                fit = loglog_fit(x, y)
                slopes.append(fit[0] if fit else None)
                if fit:
                    xx = np.geomspace(x.min() / 1.3, x.max() * 1.3, 20)
                    ax.plot(xx, 10 ** fit[1] * xx ** fit[0], "-", color=colour,
                                    alpha=alpha, lw=0.9)
            if base not in handles:
                # With one region the legend carries the slope of L1 against N.
                slope_text = (f" (slope {slopes[0]:+.2f})"
                              if nrows == 1 and slopes and slopes[0] is not None else "")
                handles[base] = (base + slope_text, plt.Line2D(
                    [], [], color=colour, alpha=alpha, marker="o", ms=2.5, lw=0.9))
        for j in range(2):
            ax = axs[i][j]
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.yaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False,
                                                                 minor_thresholds=(2, 0.5)))
        title = REGION_TITLES.get(region, region)
        q = QUANTITY.get(test, "Q")
        axs[i][0].set_ylabel(f"L1({q})" + (f" {title.lower()}" if title else "") + " (code units)")
    axs[-1][0].set_xlabel("Number of particles $N$")
    axs[-1][1].set_xlabel("Wall-clock time (s)")
    fig.suptitle(f"{test.capitalize()} convergence" + (f", {style.kernel_label(kernel)}" if kernel else ""),
                 fontsize=7.5, y=0.995)
    fig.tight_layout(pad=0.3, h_pad=0.3, w_pad=0.3)
    ncol = 2 if len(handles) > 3 else 1
    # Below the axes; the tight bounding box used when saving takes it in.
    fig.legend([h for _, h in handles.values()], [t for t, _ in handles.values()],
               loc="upper center", ncol=ncol, bbox_to_anchor=(0.5, 0.0), fontsize=5.8,
               handlelength=1.5, columnspacing=1.0)
    return style.save(fig, out_prefix)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the plot-convergence sub-command."""
    parser.add_argument("--scores", required=True, nargs="+",
                        help="JSON score records (files, or files holding a list) and/or a scores CSV")
    parser.add_argument("--out", required=True, help="output prefix (PREFIX.png, PREFIX.pdf)")
    parser.add_argument("--test", choices=("sedov", "gresho", "evrard", "sod"))
    parser.add_argument("--kernel", help="keep only this kernel (as in the paper's figures)")
    parser.add_argument("--region", nargs="+", help="regions to plot (default: all)")
    parser.add_argument("--muted", nargs="+", default=["da", "gizmo-mfv", "mfv"],
                        help="schemes drawn faintly (the paper greys DA and MFV)")
    parser.add_argument("--fiducial", type=positive_int, help="resolution label drawn as a star")


def run_cli(args: argparse.Namespace) -> int:
    """Make the figure."""
    rows = load_rows(args.scores)
    for path in plot_convergence(rows, args.out, args.test, args.kernel, args.region,
                                 args.muted, args.fiducial):
        print(f"plot-convergence: wrote {path}")
    return 0
