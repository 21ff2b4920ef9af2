"""`ics cold-collapse`: a uniform cold sphere collapsing under its own gravity (open box).

M = 1, R = 1, G = 1: every shell reaches the centre together at the free-fall time
t_ff = (pi/2) sqrt(R^3 / (2 G M)) = 1.1107; the pressure of the nearly cold gas (thermal energy
`thermal_ratio` x |E_pot| = 3/5 G M^2 / R) stops it and a bounce shock runs out. No exact
solution past t_ff: the check is that the total energy (statistics.txt E_tot) is conserved.
Centre (50, 50, 50) of a box of side 100, as the Evrard test.
"""
from __future__ import annotations

import math

import numpy as np

from . import DEFAULT_ETA, ICError
from .hdf5_ic import ParticleSet, sequential_ids
from .lattice import sphere_lattice

TOTAL_MASS = 1.0
RADIUS = 1.0
BOX_SIDE = 100.0
T_END = 1.3
DT_MIN = 1e-8
DT_MAX = 1e-3
H_MAX = 0.5
SOFTENING = 0.01
OUTPUT_LIST = (0.5, 1.0, 1.1)
STATS_DT = 1e-2


def free_fall_time(mass: float = TOTAL_MASS, radius: float = RADIUS, g: float = 1.0) -> float:
    return 0.5 * math.pi * math.sqrt(radius**3 / (2.0 * g * mass))


def potential_energy(mass: float = TOTAL_MASS, radius: float = RADIUS, g: float = 1.0) -> float:
    """E_pot of a uniform sphere, -3/5 G M^2 / R."""
    return -0.6 * g * mass**2 / radius


def make_cold_collapse(n_across: int, thermal_ratio: float, jitter: float = 0.0,
                       seed: int = 0) -> ParticleSet:
    if thermal_ratio <= 0:
        raise ICError(f"--thermal-ratio must be > 0, got {thermal_ratio}")
    centre = np.full(3, 0.5 * BOX_SIDE)
    pos, dx = sphere_lattice(n_across, RADIUS, centre, jitter, seed)
    n = pos.shape[0]
    u = thermal_ratio * abs(potential_energy()) / TOTAL_MASS
    return ParticleSet(box=np.full(3, BOX_SIDE), pos=pos, vel=np.zeros((n, 3)),
                       mass=np.full(n, TOTAL_MASS / n), h=np.full(n, DEFAULT_ETA * dx),
                       u=np.full(n, u), ids=sequential_ids(n))
