#pragma once
// The GIZMO slope limiters (docs/physics.md 2.5): the cell-wide limiter of SWIFT
// hydro_slope_limiters_cell.h and the pair-wise face limiter of hydro_slope_limiters_face.h.
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "core/vec3.hpp"

namespace arena::gizmo {

// Cell-wide limiter: g = |grad| r_max, alpha = min(1, (phi_max - phi)/g, (phi - phi_min)/g),
// grad <- alpha grad; skipped when g = 0. With phi excluded from the extrema, alpha < 0 at a
// local extremum and the gradient flips with a small magnitude (SWIFT's behaviour). Returns alpha.
inline double limit_cell_gradient(Vec3& gradient, double phi, double phi_min, double phi_max, double r_max) {
  const double g = norm(gradient) * r_max;
  if (!(g > 0)) return 1.0;
  const double alpha = std::min({1.0, (phi_max - phi) / g, (phi - phi_min) / g});
  gradient *= alpha;
  return alpha;
}

// std::min and std::max by value: the references they return become masked loads when the flux
// is evaluated in SIMD lanes (gizmo_flux_batch.hpp).
inline double min_of(double a, double b) { return b < a ? b : a; }
inline double max_of(double a, double b) { return a < b ? b : a; }

// SWIFT same_signf: compares sign bits, so +0 counts as positive.
inline bool same_sign(double a, double b) { return std::copysign(1.0, a) == std::copysign(1.0, b); }

struct FaceBounds {
  double minus;  // phi^-
  double plus;   // phi^+
};

// phi^+ and phi^- of the face limiter for the pair values (psi_1 = 1/2). Both arms of each
// choice are computed and then selected, so that the SIMD lanes need no branch.
inline FaceBounds face_limiter_bounds(double phi_i, double phi_j) {
  constexpr double psi1 = 0.5;
  const double delta1 = psi1 * std::abs(phi_i - phi_j);
  const double phi_min = min_of(phi_i, phi_j), phi_max = max_of(phi_i, phi_j);
  const double plus_shift = phi_max + delta1;
  const double plus_scaled = phi_max / (1.0 + delta1 / (std::abs(phi_max) + FLT_MIN));
  const double minus_shift = phi_min - delta1;
  const double minus_scaled = phi_min / (1.0 + delta1 / (std::abs(phi_min) + FLT_MIN));
  return {same_sign(minus_shift, phi_min) ? minus_shift : minus_scaled,
          same_sign(plus_shift, phi_max) ? plus_shift : plus_scaled};
}

// The face value at side i: phi_mid0 = phi_i + grad phi_i . (x_f - x_i) is the unlimited
// reconstruction, distance_ratio = |x_f - x_i| / r_ij (psi_2 = 1/4). `bounds` are the pair's
// face_limiter_bounds, shared by both sides so that its four divisions are done once a pair
// (with the arguments swapped they differ only in the sign of a zero bound, for phi = +0 and -0).
inline double limit_face_value(double phi_i, double phi_j, double phi_mid0, double distance_ratio,
                               const FaceBounds& bounds) {
  constexpr double psi2 = 0.25;
  const double delta2 = psi2 * std::abs(phi_i - phi_j);
  const double phi_bar = phi_i + distance_ratio * (phi_j - phi_i);
  const double rising = max_of(bounds.minus, min_of(phi_bar + delta2, phi_mid0));
  const double falling = min_of(bounds.plus, max_of(phi_bar - delta2, phi_mid0));
  return phi_i < phi_j ? rising : falling;
}
inline double limit_face_value(double phi_i, double phi_j, double phi_mid0, double distance_ratio) {
  return limit_face_value(phi_i, phi_j, phi_mid0, distance_ratio, face_limiter_bounds(phi_i, phi_j));
}

}  // namespace arena::gizmo
