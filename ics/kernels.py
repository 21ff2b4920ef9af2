"""SPH kernels of docs/physics.md 1.3: W(r, h) = C / H^3 w(r / H), H = gamma_K h (3D)."""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from . import ICError


def _w_cubic(q: np.ndarray) -> np.ndarray:
    return (1.0 - q) ** 3 - 4.0 * np.clip(0.5 - q, 0.0, None) ** 3


def _w_quintic(q: np.ndarray) -> np.ndarray:
    return ((1.0 - q) ** 5 - 6.0 * np.clip(2.0 / 3.0 - q, 0.0, None) ** 5
            + 15.0 * np.clip(1.0 / 3.0 - q, 0.0, None) ** 5)


def _w_wendland_c2(q: np.ndarray) -> np.ndarray:
    return (1.0 - q) ** 4 * (1.0 + 4.0 * q)


@dataclasses.dataclass(frozen=True)
class Kernel:
    """A compact kernel: normalisation C (3D), support ratio gamma_K = H/h, shape w(q)."""

    name: str
    norm: float
    gamma_k: float
    shape: Callable[[np.ndarray], np.ndarray]

    def w(self, r: np.ndarray, h: np.ndarray | float) -> np.ndarray:
        """Kernel value W(r, h) in 1/length^3; zero for r >= gamma_K h, clamped >= 0."""
        big_h = self.gamma_k * np.asarray(h, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / big_h
        inside = q < 1.0
        vals = np.where(inside, self.shape(np.minimum(q, 1.0)), 0.0)
        return self.norm / big_h**3 * np.clip(vals, 0.0, None)

    def neighbour_number(self, eta: float) -> float:
        """Equivalent neighbour number (4 pi / 3) (gamma_K eta)^3 (docs/physics.md 1.4)."""
        return 4.0 * math.pi / 3.0 * (self.gamma_k * eta) ** 3


KERNEL_TABLE: dict[str, Kernel] = {
    "cubic-spline": Kernel("cubic-spline", 16.0 / math.pi, math.sqrt(10.0 / 3.0), _w_cubic),
    "quintic-spline": Kernel("quintic-spline", 2187.0 / (40.0 * math.pi), math.sqrt(135.0 / 28.0),
                             _w_quintic),
    "wendland-c2": Kernel("wendland-c2", 21.0 / (2.0 * math.pi), math.sqrt(15.0 / 4.0),
                          _w_wendland_c2),
}

_ALIASES = {"cubic": "cubic-spline", "m4": "cubic-spline", "quintic": "quintic-spline",
            "m6": "quintic-spline", "wendland": "wendland-c2", "wendland_c2": "wendland-c2",
            "wc2": "wendland-c2"}


def get_kernel(name: str) -> Kernel:
    """Return the kernel called ``name`` (engine names plus a few aliases)."""
    key = _ALIASES.get(name.lower(), name.lower())
    if key not in KERNEL_TABLE:
        raise ICError(f"unknown kernel {name!r} (one of {', '.join(KERNEL_TABLE)})")
    return KERNEL_TABLE[key]
