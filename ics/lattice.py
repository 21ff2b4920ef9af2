"""Cubic lattices in a box or cut to a sphere: the starting points of the stress scenes.

The stress suite deliberately starts from lattices rather than relaxed glasses: a glass per
(scheme, kernel) would cost more than the whole matrix, and a lattice is itself part of the stress.
"""
from __future__ import annotations

import numpy as np

from . import ICError


def box_lattice(counts: tuple[int, int, int], spacing: float, jitter: float = 0.0,
                seed: int = 0) -> np.ndarray:
    """Cell-centre lattice (i+1/2) dx of counts[0] x counts[1] x counts[2] cells, with a seeded
    uniform displacement of +-jitter dx per axis (jitter < 0.5 keeps cells from swapping)."""
    if min(counts) < 1 or spacing <= 0:
        raise ICError(f"need positive lattice counts and spacing, got {counts}, {spacing}")
    if not 0.0 <= jitter < 0.5:
        raise ICError(f"jitter must be in [0, 0.5), got {jitter}")
    axes = [(np.arange(c, dtype=np.float64) + 0.5) * spacing for c in counts]
    grid = np.meshgrid(*axes, indexing="ij")
    pos = np.stack([g.ravel() for g in grid], axis=1)
    if jitter > 0:
        pos += np.random.default_rng(seed).uniform(-jitter * spacing, jitter * spacing, pos.shape)
    return pos


def sphere_lattice(n_across: int, radius: float, centre: np.ndarray, jitter: float = 0.0,
                   seed: int = 0) -> tuple[np.ndarray, float]:
    """Lattice points of an n_across^3 lattice spanning the sphere's bounding cube, kept inside
    the sphere; returns (positions, spacing)."""
    spacing = 2.0 * radius / n_across
    pos = box_lattice((n_across,) * 3, spacing, jitter, seed) - radius
    inside = np.sum(pos**2, axis=1) < radius**2
    if not np.any(inside):
        raise ICError(f"no lattice point inside the sphere (n_across = {n_across})")
    return pos[inside] + np.asarray(centre, dtype=np.float64), spacing
