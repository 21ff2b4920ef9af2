"""Glass relaxation figure (paper Fig. 1): total kinetic energy against time.

Reads one or more engine ``statistics.txt`` files (docs/formats.md: whitespace columns
``step time dt active E_kin E_therm E_pot E_tot mass p_x p_y p_z`` under a '#' header).
Sub-command ``plot-glass-energy --stats F1 F2 ... --out PREFIX [--labels ...]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from analysis.plots import style

import matplotlib.pyplot as plt  # noqa: E402

DEFAULT_COLUMNS = "step time dt active E_kin E_therm E_pot E_tot mass p_x p_y p_z".split()


def read_statistics(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a statistics.txt file keyed by the names of its '#' header line.

    Falls back to the documented column order if the header has no names.
    """
    names: list[str] | None = None
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if line.startswith("#"):
                words = line[1:].split()
                if "time" in words and "E_kin" in words:
                    names = words
            elif line.strip():
                break
    data = np.loadtxt(path, comments="#", ndmin=2)
    names = names or DEFAULT_COLUMNS[: data.shape[1]]
    return {name: data[:, i] for i, name in enumerate(names) if i < data.shape[1]}


def _default_label(path: str) -> str:
    p = Path(path)
    parent = p.parent.name
    return parent if parent and parent not in (".", "out") else p.stem


def plot_glass_energy(
    stats_paths: list[str], out_prefix: str, labels: list[str] | None = None
) -> list[str]:
    """Plot E_kin(t) for each file (log y axis); return the files written."""
    style.apply_style()
    fig, ax = plt.subplots(figsize=(style.COLUMN_WIDTH, 2.3))
    for i, path in enumerate(stats_paths):
        cols = read_statistics(path)
        t, ek = cols["time"], cols["E_kin"]
        positive = ek > 0
        label = labels[i] if labels and i < len(labels) else _default_label(path)
        colour = style.scheme_colour(label, i)
        ax.plot(t[positive], ek[positive], label=style.scheme_label(label), color=colour, lw=0.9)
    ax.set_yscale("log")
    ax.set_xlabel("Time $t$ (code units)")
    ax.set_ylabel(r"Kinetic energy $E_\mathrm{kin}$ (code units)")
    ax.set_xlim(left=0.0)
    if len(stats_paths) > 1 or labels:
        ax.legend(loc="best")
    fig.tight_layout(pad=0.3)
    return style.save(fig, out_prefix)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the plot-glass-energy sub-command."""
    parser.add_argument("--stats", required=True, nargs="+", help="statistics.txt files")
    parser.add_argument("--out", required=True, help="output prefix (PREFIX.png, PREFIX.pdf)")
    parser.add_argument("--labels", nargs="+", help="one label (or scheme name) per file")


def run_cli(args: argparse.Namespace) -> int:
    """Make the figure."""
    for path in plot_glass_energy(args.stats, args.out, args.labels):
        print(f"plot-glass-energy: wrote {path}")
    return 0
