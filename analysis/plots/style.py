"""Shared plot style: single-column figures (~3.4 in), scheme names and colours, saving.

Every figure is written as PREFIX.png (200 dpi) and PREFIX.pdf, atomically.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from toolbox.atomic import save_figure  # noqa: E402

COLUMN_WIDTH = 3.4  #: inches, single journal column
DPI = 200

RC = {
    "font.size": 7.5,
    "axes.labelsize": 7.5,
    "axes.titlesize": 7.5,
    "legend.fontsize": 6.0,
    "xtick.labelsize": 6.5,
    "ytick.labelsize": 6.5,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.minor.width": 0.4,
    "ytick.minor.width": 0.4,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "lines.linewidth": 1.0,
    "legend.frameon": False,
    "savefig.dpi": DPI,
    "pdf.fonttype": 42,
}

#: Display names of the engine's scheme identifiers (and common aliases).
SCHEME_LABELS = {
    "du": "Density-Energy",
    "minimal": "Density-Energy",
    "da": "Density-Entropy",
    "gadget2": "Density-Entropy",
    "pu": "Pressure-Energy",
    "pressure-energy": "Pressure-Energy",
    "anarchy-pu": "ANARCHY-PU",
    "gizmo-mfm": "SPH-ALE (MFM)",
    "mfm": "SPH-ALE (MFM)",
    "gizmo-mfv": "SPH-ALE (MFV)",
    "mfv": "SPH-ALE (MFV)",
}

#: Colours in the spirit of the paper's figures (tab10-based, colour-blind tolerant).
SCHEME_COLOURS = {
    "Density-Energy": "#1f77b4",
    "Density-Entropy": "#9467bd",
    "Pressure-Energy": "#2ca02c",
    "ANARCHY-PU": "#d62728",
    "SPH-ALE (MFM)": "#ff7f0e",
    "SPH-ALE (MFV)": "#bcbd22",
}
_FALLBACK = ["#17becf", "#8c564b", "#e377c2", "#7f7f7f"]

KERNEL_LABELS = {
    "cubic-spline": "cubic spline",
    "cubic": "cubic spline",
    "quintic-spline": "quintic spline",
    "quintic": "quintic spline",
    "wendland-c2": "Wendland-C2",
}

EXACT_COLOUR = "#7b3294"  #: exact solution line and the shaded L1 region


def scheme_label(scheme: str | None) -> str:
    """Display name of a scheme identifier."""
    if not scheme:
        return "unknown scheme"
    return SCHEME_LABELS.get(scheme.lower(), scheme)


def kernel_label(kernel: str | None) -> str:
    """Display name of a kernel identifier."""
    if not kernel:
        return ""
    return KERNEL_LABELS.get(kernel.lower(), kernel)


def scheme_colour(scheme: str | None, index: int = 0) -> str:
    """Colour of a scheme (fallback colours by index for unknown names)."""
    return SCHEME_COLOURS.get(scheme_label(scheme), _FALLBACK[index % len(_FALLBACK)])


def apply_style() -> None:
    """Set the shared rcParams."""
    plt.rcParams.update(RC)


def save(fig: "plt.Figure", prefix: str) -> list[str]:
    """Write PREFIX.png (200 dpi) and PREFIX.pdf; return the two paths."""
    paths = [f"{prefix}.png", f"{prefix}.pdf"]
    for p in paths:
        save_figure(fig, p, dpi=DPI)
    plt.close(fig)
    return paths
