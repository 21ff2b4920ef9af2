"""Glass quality (`ics glass-quality`): SPH density scatter and residual kinetic energy.

The density is the gather estimate of docs/physics.md 1.5, rho_i = sum_j m_j W(r_ij, h_i) with the
self term, computed with a periodic scipy cKDTree and the h stored in the file.
"""
from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from . import GAMMA, ICError
from .hdf5_ic import ParticleSet, read_particles, wrap_positions
from .kernels import Kernel, get_kernel

_CHUNK = 20000


def sph_density(ps: ParticleSet, kernel: Kernel, periodic: bool = True) -> np.ndarray:
    """SPH density of every particle (mass/length^3), self contribution included."""
    pos = wrap_positions(ps.pos, ps.box) if periodic else ps.pos
    tree = cKDTree(pos, boxsize=ps.box if periodic else None)
    support = kernel.gamma_k * ps.h
    expected = kernel.neighbour_number(float(np.median(ps.h) * ps.n ** (1 / 3) / ps.box.prod() ** (1 / 3)))
    rho = np.empty(ps.n)
    for start in range(0, ps.n, _CHUNK):
        stop = min(start + _CHUNK, ps.n)
        todo = np.arange(start, stop)
        k = int(min(ps.n, max(16, math.ceil(2.0 * expected) + 8)))
        while todo.size:
            dist, idx = tree.query(pos[todo], k=k, distance_upper_bound=float(support[todo].max()))
            dist = np.atleast_2d(dist)
            idx = np.atleast_2d(idx)
            complete = (dist[:, -1] >= support[todo]) | (k >= ps.n)
            done = todo[complete]
            d = dist[complete]
            j = idx[complete]
            valid = np.isfinite(d)
            jj = np.where(valid, j, 0)
            w = np.where(valid, kernel.w(np.where(valid, d, 0.0), ps.h[done][:, None]), 0.0)
            rho[done] = np.sum(ps.mass[jj] * w, axis=1)
            todo = todo[~complete]
            k = min(ps.n, 2 * k)
    return rho


def lattice_order(ps: ParticleSet) -> float:
    """Memory of the initial cubic lattice: mean over axes of |<exp(2 pi i n x / L)>|.

    n = N^(1/3) is the lattice's cells per side. About 1 for a (jittered) lattice and of
    order N^(-1/2) for a glass.
    """
    n_side = round(ps.n ** (1.0 / 3.0))
    phases = 2.0 * np.pi * n_side * ps.pos / ps.box
    return float(np.mean(np.abs(np.mean(np.exp(1j * phases), axis=0))))


def glass_quality(path: str | os.PathLike[str], kernel_name: str) -> dict[str, Any]:
    """Quality measures of the glass (or snapshot) at ``path``.

    Returns a JSON-ready dict: particle count, mean SPH density, its relative scatter
    std/mean, relative min/max, the residual kinetic energy per unit mass
    sum(m v^2/2)/sum(m) (velocity^2), the rms velocity over the mean sound speed
    sqrt(gamma (gamma-1) u), the minimum pair separation over the mean spacing, and the
    lattice order parameter.
    """
    ps = read_particles(path)
    if ps.n < 2:
        raise ICError(f"{os.fspath(path)}: need at least 2 particles")
    kernel = get_kernel(kernel_name)
    rho = sph_density(ps, kernel)
    mean = float(rho.mean())
    total_mass = float(ps.mass.sum())
    ekin = float(0.5 * np.sum(ps.mass * np.sum(ps.vel**2, axis=1)))
    v_rms = math.sqrt(2.0 * ekin / total_mass)
    c_s = float(np.mean(np.sqrt(GAMMA * (GAMMA - 1.0) * ps.u)))
    spacing = float((ps.box.prod() / ps.n) ** (1.0 / 3.0))
    tree = cKDTree(wrap_positions(ps.pos, ps.box), boxsize=ps.box)
    nearest, _ = tree.query(wrap_positions(ps.pos, ps.box), k=2)
    return {
        "file": os.fspath(path),
        "kernel": kernel.name,
        "num_particles": ps.n,
        "density_mean": mean,
        "density_rel_scatter": float(rho.std() / mean),
        "density_rel_min": float(rho.min() / mean),
        "density_rel_max": float(rho.max() / mean),
        "kinetic_energy_per_mass": ekin / total_mass,
        "v_rms_over_sound_speed": v_rms / c_s if c_s > 0 else float("nan"),
        "min_separation_over_spacing": float(nearest[:, 1].min() / spacing),
        "mean_nearest_over_spacing": float(nearest[:, 1].mean() / spacing),
        "lattice_order": lattice_order(ps),
    }
