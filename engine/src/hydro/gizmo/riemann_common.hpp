#pragma once
// Shared types and helpers of the GIZMO (SPH-ALE) Riemann solvers (docs/physics.md §2.5-2.7).
//
// Conventions used by every solver in riemann_*.hpp:
// - A RiemannState is a primitive state W = (rho, w, P). The velocity is given in the FACE frame,
//   i.e. already boosted by -v_f (w_face = w_lab - v_f).
// - n is the unit face normal, pointing from the left state (particle i) to the right state (j).
// - A Flux is the flux through a unit face area, counted positive from left to right:
//   mass, momentum (vector) and TOTAL energy. The solvers return it in the LAB frame: they de-boost
//   the face-frame flux with deboost() below (energy first, then momentum; PHYSICS §2.7).
// - gamma is the adiabatic index (PHYSICS default 5/3; tests use 1.4 as well).
#include <cmath>

#include "core/vec3.hpp"

namespace arena::gizmo {

/// Primitive state of one side of a face: density, velocity (face frame) and pressure.
struct RiemannState {
  double rho = 0;
  Vec3 v{};
  double P = 0;
};

/// Flux through a unit face area, from left to right (total energy flux in `energy`).
struct Flux {
  double mass = 0;
  Vec3 momentum{};
  double energy = 0;

  constexpr Flux& operator+=(const Flux& o) {
    mass += o.mass;
    momentum += o.momentum;
    energy += o.energy;
    return *this;
  }
  constexpr Flux& operator-=(const Flux& o) {
    mass -= o.mass;
    momentum -= o.momentum;
    energy -= o.energy;
    return *this;
  }
  constexpr Flux& operator*=(double s) {
    mass *= s;
    momentum *= s;
    energy *= s;
    return *this;
  }
};

constexpr Flux operator+(Flux a, const Flux& b) { return a += b; }
constexpr Flux operator-(Flux a, const Flux& b) { return a -= b; }
constexpr Flux operator-(const Flux& a) { return {-a.mass, -a.momentum, -a.energy}; }
constexpr Flux operator*(Flux a, double s) { return a *= s; }
constexpr Flux operator*(double s, Flux a) { return a *= s; }

/// Adiabatic sound speed sqrt(gamma P / rho); 0 for vacuum (rho <= 0) or P <= 0.
inline double sound_speed(double rho, double P, double gamma) {
  return (rho > 0.0 && P > 0.0) ? std::sqrt(gamma * P / rho) : 0.0;
}

/// Physical Euler flux of state W through a face with unit normal n, in the frame where W's
/// velocity is given: (rho u, rho u w + P n, u (rho e + P)) with u = w.n and
/// rho e = P/(gamma-1) + rho |w|^2 / 2. No division, so vacuum (rho = P = 0) gives zero.
constexpr Flux euler_flux(const RiemannState& W, const Vec3& n, double gamma) {
  const double u = dot(W.v, n);
  const double rho_u = W.rho * u;
  const double rho_e = W.P / (gamma - 1.0) + 0.5 * W.rho * norm2(W.v);
  return {rho_u, rho_u * W.v + W.P * n, u * (rho_e + W.P)};
}

/// De-boost a face-frame flux to the lab frame for a face moving with v_f (PHYSICS §2.7):
/// F_E += v_f.F_p + |v_f|^2 F_m / 2, THEN F_p += v_f F_m (the order matters).
constexpr Flux deboost(Flux f, const Vec3& v_f) {
  f.energy += dot(v_f, f.momentum) + 0.5 * norm2(v_f) * f.mass;
  f.momentum += f.mass * v_f;
  return f;
}

/// SWIFT's riemann_is_vacuum: true if either side is vacuum (rho = 0) or the two states generate
/// vacuum, 2 (a_L + a_R)/(gamma - 1) <= u_R - u_L (u = normal velocities, a = sound speeds).
constexpr bool is_vacuum(double rhoL, double rhoR, double uL, double uR, double aL, double aR, double gamma) {
  return !(rhoL > 0.0) || !(rhoR > 0.0) || 2.0 * (aL + aR) / (gamma - 1.0) <= uR - uL;
}

}  // namespace arena::gizmo
