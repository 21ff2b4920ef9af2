"""SPH Arena initial conditions (docs/physics.md sections 5 and 5.1-5.5).

Run as ``/usr/bin/python3 -m ics <subcommand> ...`` from the repository root.
All quantities are in code units (cgs-1, docs/physics.md 1.1).
"""
from __future__ import annotations

__version__ = "1.0.0"

#: Adiabatic index of the ideal gas used by every test (docs/physics.md 1.1).
GAMMA: float = 5.0 / 3.0

#: Default resolution parameter eta (docs/physics.md 1.4).
DEFAULT_ETA: float = 1.2348

#: Default CFL number of every test (docs/physics.md 2.0).
DEFAULT_CFL: float = 0.1

#: Kernel names accepted by the engine's ``Scheme.kernel`` (docs/physics.md 1.3).
KERNELS: tuple[str, ...] = ("cubic-spline", "quintic-spline", "wendland-c2")


class ICError(Exception):
    """A user-facing error: bad argument or unusable input file (exit code 1)."""
