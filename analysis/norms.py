"""L1 norms per particle (paper eq. 19) and the scoring regions of each test (docs/physics.md 5).

L1 = (1/n) sum_i |Q_i - Q_true(x_i)| over the n particles inside a region, with Q_true
the exact (or reference) solution at the particle's coordinate.  The regions:

* Sedov: pressure, 0.2 < r < 0.45, r the 3D distance from the box centre.
* Gresho: azimuthal velocity v_phi = (-(y-1/2) v_x + (x-1/2) v_y)/R, 0.02 < R < 0.6,
  R the cylindrical radius (normative).  ``gresho_radius="spherical"`` is the paper
  script's variant, which uses the 3D radius for the mask, v_phi and v_phi(R).
* Evrard: pressure, 0.05 < r < 0.9, against the 1D reference file (linear interpolation).
* Sod: pressure in three apertures |x - x_k| < 0.05 centred at the snapshot time on the
  rarefaction tail, the contact and the shock; plus ``tube``, 0.26 < x < 1.63, the part
  of the periodic 2 x 0.5 x 0.5 box that the inverted Sod problem at x = 0 = 2 does not
  reach before t = 0.2 (outside it the single-interface exact solution does not apply).
  ``sod_variant="script"`` scores against the paper script's solution (docs/physics.md 6.10).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from analysis.exact import gresho as gresho_exact
from analysis.exact.evrard import EvrardReference
from analysis.exact.sedov import sedov_solution
from analysis.exact.sod import sod_solution
from analysis.snapshot import Snapshot

TESTS = ("sedov", "gresho", "evrard", "sod")
SodVariant = Literal["exact", "script"]
GreshoRadius = Literal["cylindrical", "spherical"]

SEDOV_SHELL = (0.2, 0.45)
GRESHO_ANNULUS = (0.02, 0.6)
EVRARD_SHELL = (0.05, 0.9)
SOD_APERTURE_HALF_WIDTH = 0.05
SOD_TUBE = (0.26, 1.63)


@dataclass(frozen=True)
class Region:
    """An open interval lo < coordinate < hi on which the L1 norm is taken."""

    name: str
    lo: float
    hi: float

    def mask(self, coordinate: np.ndarray) -> np.ndarray:
        """Boolean mask of the particles inside the region."""
        return (coordinate > self.lo) & (coordinate < self.hi)


@dataclass(frozen=True)
class RegionNorm:
    """L1 norm over one region and the number of particles it used."""

    region: Region
    l1: float
    n_particles: int


@dataclass(frozen=True)
class Comparison:
    """Particles of a snapshot next to the exact solution of their test.

    ``coordinate``/``value``/``expected`` are per particle; ``curve_x``/``curve_y`` sample
    the exact solution for plotting; ``regions`` are the scoring regions at this time.
    """

    test: str
    time: float
    quantity: str
    coordinate_name: str
    coordinate: np.ndarray
    value: np.ndarray
    expected: np.ndarray
    curve_x: np.ndarray
    curve_y: np.ndarray
    regions: tuple[Region, ...]
    plot_range: tuple[float, float]


def l1_norm(observed: np.ndarray, expected: np.ndarray) -> float:
    """Mean absolute difference per particle (paper eq. 19); NaN for no particles."""
    observed = np.asarray(observed, dtype=float)
    if observed.size == 0:
        return float("nan")
    return float(np.mean(np.abs(observed - np.asarray(expected, dtype=float))))


def region_norms(comparison: Comparison) -> dict[str, RegionNorm]:
    """L1 norm of ``comparison`` in each of its regions, keyed by region name."""
    out: dict[str, RegionNorm] = {}
    for region in comparison.regions:
        m = region.mask(comparison.coordinate)
        out[region.name] = RegionNorm(
            region, l1_norm(comparison.value[m], comparison.expected[m]), int(np.count_nonzero(m))
        )
    return out


def compare_sedov(snapshot: Snapshot, energy: float = 1.0) -> Comparison:
    """Sedov pressure against the converged similarity solution (rho0 = 1, P0 = 1e-6)."""
    sol = sedov_solution(snapshot.time, energy=energy)
    r = snapshot.spherical_radius()
    curve_x = np.concatenate([sol.radius, [sol.shock_radius, 0.6]])
    curve_y = np.concatenate([sol.pressure, [sol.p0, sol.p0]])
    return Comparison(
        "sedov", snapshot.time, "pressure", "r", r, snapshot.pressures,
        sol.evaluate(r, "pressure"), curve_x, curve_y,
        (Region("shell", *SEDOV_SHELL),), (0.0, 0.5),
    )


def compare_gresho(snapshot: Snapshot, radius: GreshoRadius = "cylindrical") -> Comparison:
    """Gresho azimuthal velocity against v_phi(R) (stationary solution)."""
    d = snapshot.offsets()
    rad = snapshot.cylindrical_radius() if radius == "cylindrical" else snapshot.spherical_radius()
    with np.errstate(invalid="ignore", divide="ignore"):
        v_phi = (-d[:, 1] * snapshot.velocities[:, 0] + d[:, 0] * snapshot.velocities[:, 1]) / rad
    v_phi = np.where(rad > 0, v_phi, 0.0)
    curve_x = np.linspace(0.0, 0.7, 701)
    return Comparison(
        "gresho", snapshot.time, "v_phi", "R" if radius == "cylindrical" else "r", rad, v_phi,
        gresho_exact.azimuthal_velocity(rad), curve_x, gresho_exact.azimuthal_velocity(curve_x),
        (Region("annulus", *GRESHO_ANNULUS),), (0.0, 0.7),
    )


def compare_evrard(snapshot: Snapshot, reference: EvrardReference) -> Comparison:
    """Evrard pressure against the 1D reference, linearly interpolated in r."""
    r = snapshot.spherical_radius()
    return Comparison(
        "evrard", snapshot.time, "pressure", "r", r, snapshot.pressures,
        reference.interpolate("pressure", r), reference.radius, reference.pressure,
        (Region("shell", *EVRARD_SHELL),), (0.012, 1.1),
    )


def compare_sod(snapshot: Snapshot, variant: SodVariant = "exact") -> Comparison:
    """Sod pressure against the exact Riemann solution (or the paper-script variant).

    Apertures are centred on the feature positions of the chosen solution at the
    snapshot time; ``tube`` is the region free of the periodic inverted problem.
    """
    t = snapshot.time
    if t <= 0.0:
        raise ValueError("Sod scoring needs a snapshot at t > 0")
    sol = sod_solution(t, variant)
    x = snapshot.coordinates[:, 0]
    pos = sol.feature_positions(t)
    w = SOD_APERTURE_HALF_WIDTH
    regions = (
        Region("rarefaction", pos["rarefaction_tail"] - w, pos["rarefaction_tail"] + w),
        Region("contact", pos["contact"] - w, pos["contact"] + w),
        Region("shock", pos["shock"] - w, pos["shock"] + w),
        Region("tube", *SOD_TUBE),
    )
    curve_x = np.linspace(SOD_TUBE[0], SOD_TUBE[1], 4001)
    curve_x = np.unique(np.concatenate([curve_x, [v + s for v in pos.values() for s in (-1e-9, 1e-9)]]))
    return Comparison(
        "sod", t, "pressure", "x", x, snapshot.pressures, sol.sample(x, t)["pressure"],
        curve_x, sol.sample(curve_x, t)["pressure"], regions, SOD_TUBE,
    )


def compare(
    test: str,
    snapshot: Snapshot,
    reference: EvrardReference | None = None,
    sod_variant: SodVariant = "exact",
    gresho_radius: GreshoRadius = "cylindrical",
) -> Comparison:
    """Dispatch to the comparison of ``test`` ('sedov', 'gresho', 'evrard', 'sod')."""
    if test == "sedov":
        return compare_sedov(snapshot)
    if test == "gresho":
        return compare_gresho(snapshot, gresho_radius)
    if test == "evrard":
        if reference is None:
            raise ValueError("the Evrard test needs a reference file (evrard-reference)")
        return compare_evrard(snapshot, reference)
    if test == "sod":
        return compare_sod(snapshot, sod_variant)
    raise ValueError(f"unknown test {test!r}; expected one of {TESTS}")
