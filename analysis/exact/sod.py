"""Exact Riemann solver (Toro 2009, ch. 4) for the Sod shock tube (docs/physics.md 5.5).

:func:`solve_riemann` finds the star pressure by Newton iteration on
f_L(p) + f_R(p) + (u_R - u_L) = 0 to a relative tolerance of 1e-12 and handles any
combination of shocks and rarefactions (no vacuum); :func:`sample` evaluates the
self-similar solution at positions x and time t.

For the project's Sod problem (gamma = 5/3; rho, P = 1, 1 | 1/8, 0.1; x0 = 1):
p* = 0.293945, u* = 0.841195, rho*_L = 0.479689, rho*_R = 0.229806, S = 1.844473;
at t = 0.2 the rarefaction head/tail, contact and shock are at 0.741801, 0.966120,
1.168239, 1.368895.

:func:`script_solution` reproduces the paper's ``sod/analyticSolution.py`` instead
(a pitfall, docs/physics.md 6.10): its Newton loop stops after one pass and returns the
two-rarefaction guess p = 0.295456, and its shock speed comes from the mass flux with
that p, so the shock sits at 1.37315.  It is tabulated on 1000 points in [0, 2) and
interpolated linearly, as the script did.  Use it only to compare with the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Variant = Literal["exact", "script"]


@dataclass(frozen=True)
class State:
    """A primitive state: density, velocity, pressure (code units)."""

    rho: float
    u: float
    p: float


#: The Sod states of docs/physics.md 5.5.
SOD_LEFT = State(1.0, 0.0, 1.0)
SOD_RIGHT = State(0.125, 0.0, 0.1)
SOD_X0 = 1.0
SOD_GAMMA = 5.0 / 3.0


@dataclass(frozen=True)
class RiemannSolution:
    """Star region and wave structure of a Riemann problem centred at x0 at t = 0."""

    left: State
    right: State
    gamma: float
    x0: float
    p_star: float
    u_star: float
    rho_star_left: float
    rho_star_right: float
    iterations: int

    def sound_speed(self, s: State) -> float:
        """c = sqrt(gamma P / rho)."""
        return math.sqrt(self.gamma * s.p / s.rho)

    @property
    def left_is_shock(self) -> bool:
        """True if the left wave is a shock (p* > P_L)."""
        return self.p_star > self.left.p

    @property
    def right_is_shock(self) -> bool:
        """True if the right wave is a shock (p* > P_R)."""
        return self.p_star > self.right.p

    def wave_speeds(self) -> dict[str, float]:
        """Signal speeds: left head/tail (equal for a shock), contact, right tail/head."""
        g = self.gamma
        cl, cr = self.sound_speed(self.left), self.sound_speed(self.right)
        speeds: dict[str, float] = {"contact": self.u_star}
        if self.left_is_shock:
            s = self.left.u - cl * math.sqrt(
                (g + 1) / (2 * g) * self.p_star / self.left.p + (g - 1) / (2 * g)
            )
            speeds["left_head"] = speeds["left_tail"] = s
        else:
            c_star = cl * (self.p_star / self.left.p) ** ((g - 1) / (2 * g))
            speeds["left_head"] = self.left.u - cl
            speeds["left_tail"] = self.u_star - c_star
        if self.right_is_shock:
            s = self.right.u + cr * math.sqrt(
                (g + 1) / (2 * g) * self.p_star / self.right.p + (g - 1) / (2 * g)
            )
            speeds["right_head"] = speeds["right_tail"] = s
        else:
            c_star = cr * (self.p_star / self.right.p) ** ((g - 1) / (2 * g))
            speeds["right_head"] = self.right.u + cr
            speeds["right_tail"] = self.u_star + c_star
        return speeds

    def feature_positions(self, time: float) -> dict[str, float]:
        """Positions at ``time`` of the Sod features that are scored.

        Keys: rarefaction_head, rarefaction_tail, contact, shock (left rarefaction,
        right shock, as in the Sod problem).
        """
        s = self.wave_speeds()
        return {
            "rarefaction_head": self.x0 + s["left_head"] * time,
            "rarefaction_tail": self.x0 + s["left_tail"] * time,
            "contact": self.x0 + s["contact"] * time,
            "shock": self.x0 + s["right_head"] * time,
        }

    def sample(self, x: np.ndarray, time: float) -> dict[str, np.ndarray]:
        """Exact rho, u (velocity), P at positions x and ``time`` > 0 (Toro 4.5)."""
        g = self.gamma
        xi = (np.asarray(x, dtype=float) - self.x0) / time
        rho = np.empty_like(xi)
        u = np.empty_like(xi)
        p = np.empty_like(xi)
        sp = self.wave_speeds()
        for side, sign in (("left", -1.0), ("right", 1.0)):
            st = self.left if side == "left" else self.right
            c = self.sound_speed(st)
            rho_star = self.rho_star_left if side == "left" else self.rho_star_right
            head, tail = sp[f"{side}_head"], sp[f"{side}_tail"]
            # sign * xi increases outward from the contact on both sides
            on_side = (xi < self.u_star) if side == "left" else (xi >= self.u_star)
            outer = on_side & (sign * xi >= sign * head)
            star = on_side & (sign * xi < sign * tail)
            fan = on_side & ~outer & ~star
            rho[outer], u[outer], p[outer] = st.rho, st.u, st.p
            rho[star], u[star], p[star] = rho_star, self.u_star, self.p_star
            if np.any(fan):
                # Toro (4.56) / (4.63); sign = -1 for the left fan.
                base = 2.0 / (g + 1) - sign * (g - 1) / ((g + 1) * c) * (st.u - xi[fan])
                rho[fan] = st.rho * base ** (2.0 / (g - 1))
                u[fan] = 2.0 / (g + 1) * (-sign * c + 0.5 * (g - 1) * st.u + xi[fan])
                p[fan] = st.p * base ** (2.0 * g / (g - 1))
        return {"density": rho, "velocity": u, "pressure": p}


def _pressure_function(p: float, s: State, g: float) -> tuple[float, float]:
    """Toro's f_K(p) and its derivative for side state s."""
    c = math.sqrt(g * s.p / s.rho)
    if p > s.p:
        a = 2.0 / ((g + 1) * s.rho)
        b = (g - 1) / (g + 1) * s.p
        root = math.sqrt(a / (p + b))
        return (p - s.p) * root, root * (1.0 - 0.5 * (p - s.p) / (p + b))
    ratio = p / s.p
    f = 2.0 * c / (g - 1) * (ratio ** ((g - 1) / (2 * g)) - 1.0)
    df = 1.0 / (s.rho * c) * ratio ** (-(g + 1) / (2 * g))
    return f, df


def solve_riemann(
    left: State = SOD_LEFT,
    right: State = SOD_RIGHT,
    gamma: float = SOD_GAMMA,
    x0: float = SOD_X0,
    tolerance: float = 1e-12,
    max_iterations: int = 100,
) -> RiemannSolution:
    """Exact star state by Newton iteration (relative change < ``tolerance``).

    Starts from the two-rarefaction guess (Toro 4.46).  Raises ValueError if the
    states generate a vacuum, RuntimeError if Newton does not converge.
    """
    g = gamma
    cl = math.sqrt(g * left.p / left.rho)
    cr = math.sqrt(g * right.p / right.rho)
    du = right.u - left.u
    if 2.0 / (g - 1) * (cl + cr) <= du:
        raise ValueError("the initial states generate a vacuum")
    z = (g - 1) / (2 * g)
    p = ((cl + cr - 0.5 * (g - 1) * du) / (cl / left.p**z + cr / right.p**z)) ** (1.0 / z)
    for iteration in range(1, max_iterations + 1):
        fl, dfl = _pressure_function(p, left, g)
        fr, dfr = _pressure_function(p, right, g)
        p_new = p - (fl + fr + du) / (dfl + dfr)
        if p_new <= 0.0:
            p_new = 1e-6 * p
        change = 2.0 * abs(p_new - p) / (p_new + p)
        p = p_new
        if change < tolerance:
            break
    else:
        raise RuntimeError("Newton iteration for p* did not converge")
    fl, _ = _pressure_function(p, left, g)
    fr, _ = _pressure_function(p, right, g)
    u_star = 0.5 * (left.u + right.u) + 0.5 * (fr - fl)
    gr = (g - 1) / (g + 1)

    def star_density(s: State) -> float:
        ratio = p / s.p
        if ratio > 1.0:
            return s.rho * (ratio + gr) / (gr * ratio + 1.0)
        return s.rho * ratio ** (1.0 / g)

    return RiemannSolution(
        left, right, g, x0, p, u_star, star_density(left), star_density(right), iteration
    )


@dataclass(frozen=True)
class ScriptSodSolution:
    """The paper script's tabulated Sod solution (see the module docstring)."""

    time: float
    x: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    p_star: float
    u_star: float
    positions: dict[str, float]

    def feature_positions(self, time: float | None = None) -> dict[str, float]:
        """Feature positions at the time the table was built (``time`` is ignored)."""
        return dict(self.positions)

    def sample(self, x: np.ndarray, time: float | None = None) -> dict[str, np.ndarray]:
        """Linear interpolation of the table (linear extrapolation beyond it, as interp1d)."""
        x = np.asarray(x, dtype=float)
        out = {}
        for name in ("density", "velocity", "pressure"):
            table = getattr(self, name)
            values = np.interp(x, self.x, table)
            lo, hi = x < self.x[0], x > self.x[-1]
            slope_lo = (table[1] - table[0]) / (self.x[1] - self.x[0])
            slope_hi = (table[-1] - table[-2]) / (self.x[-1] - self.x[-2])
            values[lo] = table[0] + slope_lo * (x[lo] - self.x[0])
            values[hi] = table[-1] + slope_hi * (x[hi] - self.x[-1])
            out[name] = values
        return out


def script_solution(
    time: float,
    left: State = SOD_LEFT,
    right: State = SOD_RIGHT,
    gamma: float = SOD_GAMMA,
    n_points: int = 1000,
) -> ScriptSodSolution:
    """Re-implementation of the paper's ``sod/analyticSolution.py`` (left fan, right shock).

    p* is the two-rarefaction guess, u* = u_L - f_L(p*), the shock speed is
    u_R + c_R^2 (p*/P_R - 1)/(gamma (u* - u_R)); the table has ``n_points`` samples
    x = 1 + (-1 + 2 i/n_points), i = 0 .. n_points-1.
    """
    g = gamma
    cl = math.sqrt(g * left.p / left.rho)
    cr = math.sqrt(g * right.p / right.rho)
    beta = (g - 1) / (2 * g)
    gr = (g - 1) / (g + 1)
    p3 = (
        (cl + cr + (left.u - right.u) * 0.5 * (g - 1)) / (cl / left.p**beta + cr / right.p**beta)
    ) ** (1.0 / beta)
    fl, _ = _pressure_function(p3, left, g)
    v3 = left.u - fl
    if not (p3 > right.p and p3 <= left.p):
        raise ValueError("script variant implemented for a left rarefaction and right shock")
    v_right = right.u + cr**2 * (p3 / right.p - 1.0) / (g * (v3 - right.u))
    v_left = cl - 0.5 * (g + 1) * v3 + 0.5 * (g - 1) * left.u
    x12 = -(cl - left.u) * time
    x23 = -abs(v_left) * time
    x34 = v3 * time
    x45 = abs(v_right) * time
    xs = -1.0 + np.arange(n_points) * (2.0 / n_points)
    rho = np.full(n_points, right.rho)
    vel = np.full(n_points, right.u)
    prs = np.full(n_points, right.p)
    regions = [
        (xs <= x12, left.rho, left.u, left.p),
        ((xs >= x23) & (xs < x34), left.rho * (p3 / left.p) ** (1.0 / g), v3, p3),
        ((xs >= x34) & (xs < x45), right.rho * (gr + p3 / right.p) / (1.0 + gr * p3 / right.p), v3, p3),
    ]
    for mask, r_val, v_val, p_val in regions:
        rho[mask], vel[mask], prs[mask] = r_val, v_val, p_val
    fan = (xs >= x12) & (xs < x23)
    rho[fan] = left.rho * (
        gr * (0.0 - xs[fan]) / (cl * time) + gr * left.u / cl + (1.0 - gr)
    ) ** (2.0 / (g - 1))
    prs[fan] = left.p * (rho[fan] / left.rho) ** g
    vel[fan] = (1.0 - gr) * (cl - (0.0 - xs[fan]) / time) + gr * left.u
    positions = {
        "rarefaction_head": x12 + 1.0,
        "rarefaction_tail": x23 + 1.0,
        "contact": x34 + 1.0,
        "shock": x45 + 1.0,
    }
    return ScriptSodSolution(time, xs + 1.0, rho, vel, prs, p3, v3, positions)


def sod_solution(time: float, variant: Variant = "exact") -> RiemannSolution | ScriptSodSolution:
    """The Sod solution used for scoring: exact Toro (default) or the paper-script variant."""
    if variant == "script":
        return script_solution(time)
    return solve_riemann()
