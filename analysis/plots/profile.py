"""Profile figure, one panel per scheme (paper Figs. 2, 4, 6 and 9).

Each panel: every particle as faint scatter, the binned mean with 1-sigma bars (black),
the exact solution as a dashed line and the L1 region(s) shaded.  Sub-command
``plot-profile --test T --snapshots S1 S2 ... --out PREFIX [--reference FILE]``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

from analysis.exact.evrard import read_reference
from analysis.norms import TESTS, Comparison, compare
from analysis.plots import style
from analysis.score import resolution_label
from analysis.snapshot import load_snapshot

import matplotlib.pyplot as plt  # noqa: E402  (style selected the Agg backend)
from matplotlib.ticker import MaxNLocator  # noqa: E402
from toolbox.cli import positive_int

MAX_SCATTER_POINTS = 200_000  #: the scatter is subsampled beyond this; statistics use all


@dataclass(frozen=True)
class Axes:
    """Axis labels and scales of one test."""

    xlabel: str
    ylabel: str
    log: bool = False
    label_corner: str = "upper right"  #: where the scheme name goes (an empty corner)


AXES = {
    "sedov": Axes("Radius $r$ (code units)", "Pressure $P$ (code units)", False, "upper left"),
    "gresho": Axes("Radius $R$ (code units)", r"Azimuthal velocity $v_\phi$ (code units)"),
    "evrard": Axes("Radius $r$ (code units)", "Pressure $P$ (code units)", True, "lower left"),
    "sod": Axes("Position $x$ (code units)", "Pressure $P$ (code units)"),
}


def binned_statistics(
    x: np.ndarray, y: np.ndarray, edges: np.ndarray, min_count: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin centres, mean and standard deviation of y in the bins of x.

    Bins with fewer than ``min_count`` particles are dropped.
    """
    index = np.digitize(x, edges) - 1
    ok = (index >= 0) & (index < len(edges) - 1) & np.isfinite(y)
    index, yv = index[ok], y[ok]
    nb = len(edges) - 1
    count = np.bincount(index, minlength=nb).astype(float)
    total = np.bincount(index, weights=yv, minlength=nb)
    total2 = np.bincount(index, weights=yv * yv, minlength=nb)
    keep = count >= min_count
    mean = np.where(keep, total / np.maximum(count, 1), np.nan)
    var = np.where(keep, total2 / np.maximum(count, 1) - mean**2, np.nan)
    std = np.sqrt(np.maximum(var, 0.0))
    if len(edges) > 1 and np.all(edges > 0) and edges[-1] / edges[0] > 20:
        centres = np.sqrt(edges[1:] * edges[:-1])
    else:
        centres = 0.5 * (edges[1:] + edges[:-1])
    return centres[keep], mean[keep], std[keep]


def _edges(comparison: Comparison, log: bool, n_bins: int) -> np.ndarray:
    lo, hi = comparison.plot_range
    if log:
        return np.geomspace(lo, hi, n_bins + 1)
    return np.linspace(lo, hi, n_bins + 1)


def _y_limits(comparisons: list[Comparison], log: bool) -> tuple[float, float]:
    values = []
    for c in comparisons:
        lo, hi = c.plot_range
        m = (c.coordinate > lo) & (c.coordinate < hi) & np.isfinite(c.value)
        if np.any(m):
            values.append(np.percentile(c.value[m], [0.5, 99.5]))
        if np.any(m):  # the exact curve only where there are particles to compare
            lo, hi = max(lo, float(c.coordinate[m].min())), min(hi, float(c.coordinate[m].max()))
        cm = (c.curve_x >= lo) & (c.curve_x <= hi)
        values.append([np.min(c.curve_y[cm]), np.max(c.curve_y[cm])])
    arr = np.asarray(values, dtype=float)
    if log:
        pos = arr[arr > 0]
        ymin, ymax = (float(pos.min()), float(pos.max())) if pos.size else (1e-3, 1.0)
        return ymin / 2.0, ymax * 2.0
    ymin, ymax = float(np.min(arr)), float(np.max(arr))
    pad = 0.08 * (ymax - ymin if ymax > ymin else 1.0)
    return ymin - pad, ymax + pad


def plot_panel(ax: "plt.Axes", comparison: Comparison, label: str, colour: str, n_bins: int) -> None:
    """Draw one scheme's panel."""
    axes = AXES[comparison.test]
    for region in comparison.regions:
        if comparison.test == "sod" and region.name == "tube":
            continue  # the tube spans the whole plotted range
        ax.axvspan(region.lo, region.hi, color=style.EXACT_COLOUR, alpha=0.12, lw=0, zorder=0)
    x, y = comparison.coordinate, comparison.value
    if x.size > MAX_SCATTER_POINTS:
        pick = np.random.default_rng(0).choice(x.size, MAX_SCATTER_POINTS, replace=False)
        xs, ys = x[pick], y[pick]
    else:
        xs, ys = x, y
    ax.scatter(xs, ys, s=0.4, c=colour, alpha=0.15, lw=0, rasterized=True, zorder=1)
    centres, mean, std = binned_statistics(x, y, _edges(comparison, axes.log, n_bins))
    ax.errorbar(centres, mean, yerr=std, fmt="o", ms=1.6, color="k", elinewidth=0.6,
                capsize=0, zorder=3)
    ax.plot(comparison.curve_x, comparison.curve_y, ls="--", color=style.EXACT_COLOUR,
            lw=0.9, zorder=4)
    vertical, horizontal = axes.label_corner.split()
    ax.text(0.04 if horizontal == "left" else 0.96, 0.94 if vertical == "upper" else 0.06, label,
            transform=ax.transAxes, ha=horizontal, va="top" if vertical == "upper" else "bottom")
    if axes.log:
        ax.set_xscale("log")
        ax.set_yscale("log")


def _resolution_text(test: str, n_particles: int) -> str:
    """'$N = 32^3$', or for Sod '$32^3$ | $16^3$' (left | right glass); else the count."""
    n = resolution_label(test, n_particles)
    if test == "sod" and 18 * n**3 == n_particles:
        return f"${2 * n}^3$ | ${n}^3$"
    if test != "sod" and n**3 == n_particles:
        return f"$N = {n}^3$"
    return f"N = {n_particles}"


def plot_profiles(
    test: str,
    snapshot_paths: list[str],
    out_prefix: str,
    reference_path: str | None = None,
    labels: list[str] | None = None,
    n_bins: int = 25,
    sod_variant: str = "exact",
    gresho_radius: str = "cylindrical",
) -> list[str]:
    """Make the profile figure of ``test`` for the given snapshots; return the files written."""
    style.apply_style()
    reference = read_reference(reference_path) if reference_path else None
    snapshots = [load_snapshot(p) for p in snapshot_paths]
    comparisons = [
        compare(test, s, reference, sod_variant, gresho_radius)  # type: ignore[arg-type]
        for s in snapshots
    ]
    n = len(comparisons)
    ncols = 1 if n == 1 else 2
    nrows = math.ceil(n / ncols)
    width = style.COLUMN_WIDTH
    height = (2.3 if ncols == 1 else 1.55) * nrows + 0.45
    fig, axs = plt.subplots(nrows, ncols, figsize=(width, height), sharex=True, sharey=True,
                            squeeze=False)
    ylim = _y_limits(comparisons, AXES[test].log)
    for i, (snap, comp) in enumerate(zip(snapshots, comparisons)):
        ax = axs[i // ncols][i % ncols]
        label = labels[i] if labels and i < len(labels) else style.scheme_label(snap.scheme)
        plot_panel(ax, comp, label, style.scheme_colour(snap.scheme, i), n_bins)
        ax.set_xlim(*comp.plot_range)
        ax.set_ylim(*ylim)
    for j in range(n, nrows * ncols):
        axs[j // ncols][j % ncols].set_visible(False)
    if nrows * ncols == 1:
        axs[0][0].set_xlabel(AXES[test].xlabel)
        axs[0][0].set_ylabel(AXES[test].ylabel)
    else:  # one label per figure axis, not per panel
        fig.supxlabel(AXES[test].xlabel, fontsize=style.RC["axes.labelsize"], y=0.01)
        fig.supylabel(AXES[test].ylabel, fontsize=style.RC["axes.labelsize"], x=0.01)
    if ncols > 1 and not AXES[test].log:
        for row in axs:  # keep the last tick label of a left panel off its neighbour
            row[0].xaxis.set_major_locator(MaxNLocator(nbins=5, prune="upper"))
    first = snapshots[0]
    kernel = style.kernel_label(first.kernel)
    res = _resolution_text(test, first.n_particles)
    fig.suptitle(f"{test.capitalize()}, t = {first.time:.3g}, {res}" + (f", {kernel}" if kernel else ""),
                 fontsize=7.5, y=0.995)
    fig.tight_layout(pad=0.3, h_pad=0.2, w_pad=0.2)
    fig.subplots_adjust(hspace=0.06, wspace=0.06)
    return style.save(fig, out_prefix)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the plot-profile sub-command."""
    parser.add_argument("--test", required=True, choices=TESTS)
    parser.add_argument("--snapshots", required=True, nargs="+", help="one snapshot per panel")
    parser.add_argument("--out", required=True, help="output prefix (PREFIX.png, PREFIX.pdf)")
    parser.add_argument("--reference", help="Evrard reference file")
    parser.add_argument("--labels", nargs="+", help="panel labels (default: scheme names)")
    parser.add_argument("--bins", type=positive_int, default=25, help="number of bins for the mean")
    parser.add_argument("--sod-variant", choices=("exact", "script"), default="exact")
    parser.add_argument("--gresho-radius", choices=("cylindrical", "spherical"), default="cylindrical")


def run_cli(args: argparse.Namespace) -> int:
    """Make the figure; exit code 1 on bad input."""
    if args.test == "evrard" and not args.reference:
        print("plot-profile: --reference is required for the evrard test")
        return 1
    for path in plot_profiles(args.test, args.snapshots, args.out, args.reference, args.labels,
                              args.bins, args.sod_variant, args.gresho_radius):
        print(f"plot-profile: wrote {path}")
    return 0
