"""1D spherical Lagrangian reference solution for the Evrard collapse (docs/physics.md 5.4).

SWIFT's example downloads a tabulated ``evrardCollapse3D_exact.txt`` that is not
available here, so the reference is computed with the recipe of docs/physics.md 5.4:

* ``N_s`` equal-mass shells (dm = 1/N_s) with interfaces at r_k = sqrt(k/N_s), so that
  M(<r) = r^2 (rho = 1/(2 pi r), M = R = 1); u = 0.05, v = 0 initially; G = 1.
* Velocities on the interfaces, rho/u/P at the shell centres.
* Momentum: dv_k/dt = -4 pi r_k^2 [(P+q)_k - (P+q)_{k-1}] / m_k^node - G k dm / r_k^2,
  with m^node = dm inside and dm/2 at the surface, vacuum (P+q = 0) outside, v_0 = 0.
* Energy: du_k/dt = -(P_k + q_k) (dV_k/dt) / dm, predictor-corrector with (P^n + P*)/2
  (q as the mean of the values used in the two kicks of the step, see :func:`advance`).
* Von Neumann-Richtmyer + linear viscosity:
  q_k = rho_k (2 dv^2 - 0.5 c_k dv) if dv = v_{k+1} - v_k < 0, else 0.
* KDK leapfrog with dt = min(0.25 dr_k / (c_k + |dv_k|), 0.05 sqrt(r_k / |a_k|)).

The potential energy consistent with the discrete gravity force is
W = -G sum_k (k dm) m_k^node / r_k (-> -2/3 for N_s -> infinity), so that the total
energy E_kin + E_th + W is conserved by the scheme up to the time-discretisation error.

Everything is vectorised numpy over shells; the cost is one python-level loop over
time steps.  Command line: ``python3 -m analysis evrard-reference --shells 4000 --out FILE``.
"""

from __future__ import annotations

import argparse
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from analysis import __version__
from toolbox.atomic import write_text
from toolbox.cli import positive_float, positive_int

#: Version of the generator recipe; written to (and checked in) every reference file.
GENERATOR_VERSION = "evrard1d-2"
#: Default number of shells.  Measured (2 cores, numpy): N_s = 4000 takes ~3 s and
#: 12k steps, N_s = 16000 ~65 s and 48k steps, both with |dE/E| ~ 7e-5; their
#: pressures agree to < 0.26 % for 0.05 < r < 0.9 outside +-0.005 of the shock
#: (r_s = 0.1363 vs 0.1361).  16000 is affordable once per pipeline, so it is the default.
DEFAULT_SHELLS = 16000


@dataclass(frozen=True)
class EvrardParams:
    """Physical and numerical parameters of the 1D reference run (code units)."""

    n_shells: int = DEFAULT_SHELLS
    t_end: float = 0.8
    gamma: float = 5.0 / 3.0
    gravitational_constant: float = 1.0
    u_initial: float = 0.05
    cfl: float = 0.25
    acceleration_factor: float = 0.05
    viscosity_quadratic: float = 2.0
    viscosity_linear: float = 0.5
    max_steps: int = 20_000_000


@dataclass
class EvrardState:
    """Mutable state of the Lagrangian grid.

    ``radius`` and ``velocity`` live on the N_s + 1 interfaces (index 0 is the centre),
    ``internal_energy`` and ``viscous_pressure`` on the N_s shells.
    """

    time: float
    radius: np.ndarray
    velocity: np.ndarray
    internal_energy: np.ndarray
    viscous_pressure: np.ndarray
    acceleration: np.ndarray
    steps: int = 0


@dataclass(frozen=True)
class EvrardEnergies:
    """Kinetic, thermal and potential energy of the grid (code units)."""

    kinetic: float
    thermal: float
    potential: float

    @property
    def total(self) -> float:
        """Total energy E_kin + E_th + E_pot."""
        return self.kinetic + self.thermal + self.potential


@dataclass(frozen=True)
class EvrardResult:
    """Output of a reference run at ``time``: shell-centre profiles and diagnostics."""

    time: float
    radius: np.ndarray  #: shell-centre radius ((r_k^3 + r_{k+1}^3)/2)^(1/3)
    density: np.ndarray
    velocity: np.ndarray  #: interface-averaged radial velocity
    pressure: np.ndarray
    energies_initial: EvrardEnergies
    energies_final: EvrardEnergies
    steps: int
    wall_seconds: float
    n_shells: int

    @property
    def relative_energy_error(self) -> float:
        """|E(t) - E(0)| / |E(0)|."""
        e0 = self.energies_initial.total
        return abs(self.energies_final.total - e0) / abs(e0)


class _Grid:
    """Fixed (Lagrangian) mass data of the grid, shared by all the step functions."""

    def __init__(self, params: EvrardParams) -> None:
        n = params.n_shells
        self.params = params
        self.n = n
        self.dm = 1.0 / n
        node_mass = np.full(n + 1, self.dm)
        node_mass[0] = 0.5 * self.dm  # the centre node never moves
        node_mass[-1] = 0.5 * self.dm
        self.node_mass = node_mass
        self.enclosed_mass = np.arange(n + 1) * self.dm  # mass inside interface k

    def shell_volumes(self, radius: np.ndarray) -> np.ndarray:
        """Shell volumes (4 pi/3)(r_{k+1}^3 - r_k^3)."""
        r3 = radius**3
        return (4.0 * math.pi / 3.0) * (r3[1:] - r3[:-1])

    def acceleration(self, radius: np.ndarray, total_pressure: np.ndarray) -> np.ndarray:
        """Interface accelerations from pressure + viscosity and self-gravity.

        ``total_pressure`` is P + q per shell; vacuum outside the last shell.
        """
        g = self.params.gravitational_constant
        acc = np.zeros_like(radius)
        pq = np.append(total_pressure, 0.0)  # pq[k] is the shell outside interface k
        r = radius[1:]
        dpq = pq[1:] - pq[:-1]  # (P+q)_k - (P+q)_{k-1}, k = 1..N
        acc[1:] = (
            -4.0 * math.pi * r * r * dpq / self.node_mass[1:]
            - g * self.enclosed_mass[1:] / (r * r)
        )
        return acc

    def viscosity(
        self, velocity: np.ndarray, density: np.ndarray, sound_speed: np.ndarray
    ) -> np.ndarray:
        """Von Neumann-Richtmyer + linear artificial viscosity q per shell."""
        p = self.params
        dv = velocity[1:] - velocity[:-1]
        q = density * (p.viscosity_quadratic * dv * dv - p.viscosity_linear * sound_speed * dv)
        return np.where(dv < 0.0, q, 0.0)

    def energies(self, state: EvrardState) -> EvrardEnergies:
        """Kinetic, thermal and (discretely consistent) potential energy."""
        g = self.params.gravitational_constant
        kinetic = 0.5 * float(np.sum(self.node_mass * state.velocity**2))
        thermal = self.dm * float(np.sum(state.internal_energy))
        potential = -g * float(
            np.sum(self.enclosed_mass[1:] * self.node_mass[1:] / state.radius[1:])
        )
        return EvrardEnergies(kinetic, thermal, potential)

    def timestep(self, state: EvrardState) -> float:
        """Courant and acceleration limited step, docs/physics.md 5.4 item 5."""
        p = self.params
        gm1 = p.gamma - 1.0
        c = np.sqrt(p.gamma * gm1 * state.internal_energy)
        dr = np.diff(state.radius)
        dv = np.abs(np.diff(state.velocity))
        dt_courant = p.cfl * float(np.min(dr / (c + dv)))
        a = np.abs(state.acceleration[1:])
        with np.errstate(divide="ignore"):
            dt_acc = p.acceleration_factor * float(np.min(np.sqrt(state.radius[1:] / a)))
        return min(dt_courant, dt_acc)


def initial_state(grid: _Grid) -> EvrardState:
    """Initial grid: r_k = sqrt(k/N_s), v = 0, u = u_initial, q = 0."""
    p = grid.params
    radius = np.sqrt(np.arange(grid.n + 1) / grid.n)
    velocity = np.zeros(grid.n + 1)
    u = np.full(grid.n, p.u_initial)
    q = np.zeros(grid.n)
    density = grid.dm / grid.shell_volumes(radius)
    pressure = (p.gamma - 1.0) * density * u
    acc = grid.acceleration(radius, pressure)
    return EvrardState(0.0, radius, velocity, u, q, acc)


def advance(grid: _Grid, state: EvrardState, dt: float) -> None:
    """One KDK step of length ``dt`` (in place).

    The viscosity q^{n+1/2} is evaluated with the half-step velocities and mid-step
    density and enters the closing kick (and the opening kick of the next step).  The
    energy update uses the mean (q^{n-1/2} + q^{n+1/2})/2 of the q in the two kicks of
    this step, so that the viscous work matches the kinetic energy it removes: this
    brings the total-energy error from ~1e-3 (q^{n+1/2} alone, independent of N_s) to
    ~6e-5.
    """
    p = grid.params
    gm1 = p.gamma - 1.0
    vol_old = grid.shell_volumes(state.radius)
    rho_old = grid.dm / vol_old
    v_half = state.velocity + 0.5 * dt * state.acceleration
    r_new = state.radius + dt * v_half
    r_new[0] = 0.0
    if np.any(r_new[1:] <= r_new[:-1]):
        raise RuntimeError(f"shell crossing at t = {state.time:.6g}; reduce the time step")
    vol_new = grid.shell_volumes(r_new)
    rho_new = grid.dm / vol_new
    rho_mid = 2.0 * grid.dm / (vol_old + vol_new)
    d_vol = vol_new - vol_old
    c_old = np.sqrt(p.gamma * gm1 * state.internal_energy)
    q = grid.viscosity(v_half, rho_mid, c_old)
    p_old = gm1 * rho_old * state.internal_energy
    q_work = 0.5 * (q + state.viscous_pressure)
    u_pred = state.internal_energy - (p_old + q_work) * d_vol / grid.dm
    p_pred = gm1 * rho_new * u_pred
    u_new = state.internal_energy - (0.5 * (p_old + p_pred) + q_work) * d_vol / grid.dm
    if np.any(u_new <= 0.0):
        raise RuntimeError(f"negative internal energy at t = {state.time:.6g}")
    p_new = gm1 * rho_new * u_new
    acc_new = grid.acceleration(r_new, p_new + q)
    state.velocity = v_half + 0.5 * dt * acc_new
    state.velocity[0] = 0.0
    state.radius = r_new
    state.internal_energy = u_new
    state.viscous_pressure = q
    state.acceleration = acc_new
    state.time += dt
    state.steps += 1


def run(params: EvrardParams = EvrardParams()) -> EvrardResult:
    """Run the 1D collapse to ``params.t_end`` and return the shell profiles."""
    start = _time.perf_counter()
    grid = _Grid(params)
    state = initial_state(grid)
    e_initial = grid.energies(state)
    while state.time < params.t_end * (1.0 - 1e-14):
        if state.steps >= params.max_steps:
            raise RuntimeError(f"max_steps reached at t = {state.time:.6g}")
        dt = min(grid.timestep(state), params.t_end - state.time)
        advance(grid, state, dt)
    e_final = grid.energies(state)
    r3 = state.radius**3
    r_centre = np.cbrt(0.5 * (r3[1:] + r3[:-1]))
    density = grid.dm / grid.shell_volumes(state.radius)
    velocity = 0.5 * (state.velocity[1:] + state.velocity[:-1])
    pressure = (params.gamma - 1.0) * density * state.internal_energy
    return EvrardResult(
        time=state.time,
        radius=r_centre,
        density=density,
        velocity=velocity,
        pressure=pressure,
        energies_initial=e_initial,
        energies_final=e_final,
        steps=state.steps,
        wall_seconds=_time.perf_counter() - start,
        n_shells=params.n_shells,
    )


# --------------------------------------------------------------------------- files


@dataclass(frozen=True)
class EvrardReference:
    """A reference profile read from a file: columns r, rho, v, P (code units)."""

    radius: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    metadata: dict[str, str] = field(default_factory=dict)

    def interpolate(self, quantity: str, r: np.ndarray) -> np.ndarray:
        """Linear interpolation of ``quantity`` ('density', 'velocity', 'pressure') at r.

        Outside the tabulated range the end values are used (np.interp).
        """
        return np.interp(r, self.radius, getattr(self, quantity))


def format_reference(result: EvrardResult) -> str:
    """The text of a reference file: a '#' header (generator, N_s, energies) and 4 columns."""
    ei, ef = result.energies_initial, result.energies_final
    header = [
        "SPH Arena Evrard collapse 1D Lagrangian reference (docs/physics.md 5.4)",
        f"generator: analysis.exact.evrard {__version__} recipe {GENERATOR_VERSION}",
        f"n_shells: {result.n_shells}",
        f"time: {result.time:.10g}",
        f"steps: {result.steps}",
        f"energy_initial: kin {ei.kinetic:.8e} th {ei.thermal:.8e} pot {ei.potential:.8e}"
        f" tot {ei.total:.8e}",
        f"energy_final: kin {ef.kinetic:.8e} th {ef.thermal:.8e} pot {ef.potential:.8e}"
        f" tot {ef.total:.8e}",
        f"relative_energy_error: {result.relative_energy_error:.3e}",
        "columns: r rho v P  (shell-centre radius, density, interface-mean velocity, pressure)",
    ]
    lines = [f"# {h}" for h in header]
    table = np.column_stack([result.radius, result.density, result.velocity, result.pressure])
    lines += [" ".join(f"{x:.10e}" for x in row) for row in table]
    return "\n".join(lines) + "\n"


def write_reference(path: str | Path, result: EvrardResult) -> None:
    """Atomically write a reference file (see :func:`format_reference`)."""
    write_text(path, format_reference(result))


def read_reference(path: str | Path) -> EvrardReference:
    """Read a reference file written by :func:`write_reference` (or any r rho v P table).

    Header lines ``# key: value`` are returned in ``metadata``.
    """
    metadata: dict[str, str] = {}
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if not line.startswith("#"):
                break
            key, sep, value = line[1:].partition(":")
            if sep:
                metadata[key.strip()] = value.strip()
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[1] < 4:
        raise ValueError(f"{path}: expected 4 columns r rho v P, got {data.shape[1]}")
    order = np.argsort(data[:, 0])
    data = data[order]
    return EvrardReference(data[:, 0], data[:, 1], data[:, 2], data[:, 3], metadata)


def main(argv: list[str] | None = None) -> int:
    """CLI: ``evrard-reference --shells N --out FILE [--time T]``."""
    parser = argparse.ArgumentParser(prog="analysis evrard-reference", description=__doc__)
    add_arguments(parser)
    return run_cli(parser.parse_args(argv))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the evrard-reference sub-command."""
    parser.add_argument("--shells", type=positive_int, default=DEFAULT_SHELLS, help="number of shells N_s")
    parser.add_argument("--time", type=positive_float, default=0.8, help="output time (code units)")
    parser.add_argument("--out", required=True, help="output text file")


def run_cli(args: argparse.Namespace) -> int:
    """Run the reference and write it; print a one-line summary."""
    result = run(EvrardParams(n_shells=args.shells, t_end=args.time))
    write_reference(args.out, result)
    print(
        f"evrard-reference: N_s={result.n_shells} t={result.time:.4g} steps={result.steps} "
        f"wall={result.wall_seconds:.1f}s dE/E={result.relative_energy_error:.2e} -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
