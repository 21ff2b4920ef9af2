#pragma once
// The GIZMO slope limiters (PHYSICS.md 2.5): the cell-wide limiter of SWIFT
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

// SWIFT same_signf: compares sign bits, so +0 counts as positive.
inline bool same_sign(double a, double b) { return std::signbit(a) == std::signbit(b); }

struct FaceBounds {
  double minus;  // phi^-
  double plus;   // phi^+
};

// phi^+ and phi^- of the face limiter for the pair values (psi_1 = 1/2).
inline FaceBounds face_limiter_bounds(double phi_i, double phi_j) {
  constexpr double psi1 = 0.5;
  const double delta1 = psi1 * std::abs(phi_i - phi_j);
  const double phi_min = std::min(phi_i, phi_j), phi_max = std::max(phi_i, phi_j);
  const double plus = same_sign(phi_max + delta1, phi_max) ? phi_max + delta1
                                                           : phi_max / (1.0 + delta1 / (std::abs(phi_max) + FLT_MIN));
  const double minus = same_sign(phi_min - delta1, phi_min) ? phi_min - delta1
                                                            : phi_min / (1.0 + delta1 / (std::abs(phi_min) + FLT_MIN));
  return {minus, plus};
}

// The face value at side i: phi_mid0 = phi_i + grad phi_i . (x_f - x_i) is the unlimited
// reconstruction, distance_ratio = |x_f - x_i| / r_ij (psi_2 = 1/4).
inline double limit_face_value(double phi_i, double phi_j, double phi_mid0, double distance_ratio) {
  constexpr double psi2 = 0.25;
  const double delta2 = psi2 * std::abs(phi_i - phi_j);
  const double phi_bar = phi_i + distance_ratio * (phi_j - phi_i);
  const FaceBounds bounds = face_limiter_bounds(phi_i, phi_j);
  if (phi_i < phi_j) return std::max(bounds.minus, std::min(phi_bar + delta2, phi_mid0));
  return std::min(bounds.plus, std::max(phi_bar - delta2, phi_mid0));
}

}  // namespace arena::gizmo
