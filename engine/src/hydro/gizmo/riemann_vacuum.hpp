#pragma once
// Exact solution of the Riemann problem with vacuum (Toro, "Riemann Solvers and Numerical Methods
// for Fluid Dynamics", ch. 4.6), as in SWIFT's src/riemann/riemann_vacuum.h. It needs no iteration.
// Used by the MFV flux (PHYSICS §2.7) and by the exact solver (riemann_exact.hpp).
#include <algorithm>
#include <cmath>

#include "hydro/gizmo/riemann_common.hpp"

namespace arena::gizmo {

/// A 1D state sampled from a Riemann fan at x/t = xi. `side` says which initial state the sample
/// is connected to (and hence whose tangential velocity it carries): -1 left of the contact,
/// +1 right of it, 0 vacuum (rho = u = P = 0).
struct Sample1D {
  double rho = 0;
  double u = 0;
  double P = 0;
  int side = 0;
};

namespace detail {

/// State inside a left-facing rarefaction fan (Toro eq. 4.56) at x/t = xi.
inline Sample1D left_fan(double rhoL, double uL, double PL, double aL, double xi, double gamma) {
  // Clamped at 0: round-off at the vacuum front must not feed pow() a negative base.
  const double base = std::max(0.0, 2.0 / (gamma + 1.0) + (gamma - 1.0) / ((gamma + 1.0) * aL) * (uL - xi));
  const double rho = rhoL * std::pow(base, 2.0 / (gamma - 1.0));
  const double u = 2.0 / (gamma + 1.0) * (aL + 0.5 * (gamma - 1.0) * uL + xi);
  const double P = PL * std::pow(base, 2.0 * gamma / (gamma - 1.0));
  return {rho, u, P, -1};
}

/// State inside a right-facing rarefaction fan (Toro eq. 4.63) at x/t = xi.
inline Sample1D right_fan(double rhoR, double uR, double PR, double aR, double xi, double gamma) {
  const double base = std::max(0.0, 2.0 / (gamma + 1.0) - (gamma - 1.0) / ((gamma + 1.0) * aR) * (uR - xi));
  const double rho = rhoR * std::pow(base, 2.0 / (gamma - 1.0));
  const double u = 2.0 / (gamma + 1.0) * (-aR + 0.5 * (gamma - 1.0) * uR + xi);
  const double P = PR * std::pow(base, 2.0 * gamma / (gamma - 1.0));
  return {rho, u, P, +1};
}

/// Left gas expanding into vacuum on its right (Toro 4.6.1), sampled at xi.
inline Sample1D sample_left_into_vacuum(double rhoL, double uL, double PL, double aL, double xi, double gamma) {
  if (xi <= uL - aL) return {rhoL, uL, PL, -1};        // left of the fan head
  if (xi >= uL + 2.0 * aL / (gamma - 1.0)) return {};  // beyond the vacuum front
  return left_fan(rhoL, uL, PL, aL, xi, gamma);        // only reached when aL > 0
}

/// Right gas expanding into vacuum on its left (Toro 4.6.2), sampled at xi.
inline Sample1D sample_right_into_vacuum(double rhoR, double uR, double PR, double aR, double xi, double gamma) {
  if (xi >= uR + aR) return {rhoR, uR, PR, +1};        // right of the fan head
  if (xi <= uR - 2.0 * aR / (gamma - 1.0)) return {};  // before the vacuum front
  return right_fan(rhoR, uR, PR, aR, xi, gamma);       // only reached when aR > 0
}

}  // namespace detail

/// Exact vacuum solution at x/t = xi for 1D states (rho, u, P) with sound speeds a, when
/// is_vacuum(...) holds: a vacuum side (rho <= 0), or vacuum generated between two gases
/// (Toro 4.6.3). Both sides vacuum gives vacuum.
inline Sample1D sample_vacuum(double rhoL, double uL, double PL, double aL, double rhoR, double uR, double PR,
                              double aR, double xi, double gamma) {
  const bool gasL = rhoL > 0.0;
  const bool gasR = rhoR > 0.0;
  if (!gasL && !gasR) return {};
  if (!gasR) return detail::sample_left_into_vacuum(rhoL, uL, PL, aL, xi, gamma);
  if (!gasL) return detail::sample_right_into_vacuum(rhoR, uR, PR, aR, xi, gamma);
  // Vacuum generation: the left fan ends at S*L, the right one at S*R >= S*L; vacuum between.
  const double SstarL = uL + 2.0 * aL / (gamma - 1.0);
  const double SstarR = uR - 2.0 * aR / (gamma - 1.0);
  if (xi <= SstarL) return detail::sample_left_into_vacuum(rhoL, uL, PL, aL, xi, gamma);
  if (xi >= SstarR) return detail::sample_right_into_vacuum(rhoR, uR, PR, aR, xi, gamma);
  return {};
}

/// MFV vacuum flux (PHYSICS §2.7; SWIFT riemann_solve_vacuum_flux): sample the exact vacuum
/// solution at the face (x/t = 0, face frame), take its Euler flux along n and de-boost with v_f.
/// The sample keeps the tangential velocity of the side it belongs to. States are in the face frame.
inline Flux riemann_flux_vacuum(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f,
                                double gamma) {
  const double uL = dot(L.v, n);
  const double uR = dot(R.v, n);
  const double aL = sound_speed(L.rho, L.P, gamma);
  const double aR = sound_speed(R.rho, R.P, gamma);
  const Sample1D s = sample_vacuum(L.rho, uL, L.P, aL, R.rho, uR, R.P, aR, 0.0, gamma);
  if (s.side == 0) return {};
  const RiemannState& K = s.side < 0 ? L : R;
  const double uK = s.side < 0 ? uL : uR;
  const RiemannState W{s.rho, K.v + (s.u - uK) * n, s.P};
  return deboost(euler_flux(W, n, gamma), v_f);
}

}  // namespace arena::gizmo
