#pragma once
// Kernel-consistent gravitational softening (docs/physics.md §4; SWIFT src/kernel_gravity.h,
// src/gravity/Default/gravity_iact.h).
//
// The softened pair interaction is derived from the Wendland-C2 kernel. It is parametrised by the
// Plummer-equivalent softening eps; the kernel support is H_g = 3 eps. For a pair at separation r,
// with u = r / H_g:
//   r >= H_g : phi = -G m / r,                 a = -G m r_vec / r^3
//   r <  H_g : phi = (G m / H_g) W_phi(u),     a = -(G m / H_g^3) W_f(u) r_vec
//     W_phi(u) = 3u^7 - 15u^6 + 28u^5 - 21u^4 + 7u^2 - 3
//     W_f(u)   = 21u^5 - 90u^4 + 140u^3 - 84u^2 + 14
// W_phi(1) = -1 and W_f(1) = 1 make potential and force continuous at H_g; W_phi(0) = -3 gives the
// central potential -3 G m / H_g = -G m / eps. W_f(u) = W_phi'(u) / u, so a = -grad phi.
// Here r_vec = x_target - x_source.
#include <cmath>

#include "core/vec3.hpp"

namespace arena::gravity {

/// H_g / eps: the kernel support in units of the Plummer-equivalent softening (PHYSICS §4).
inline constexpr double kSupportPerPlummerEps = 3.0;

/// Support H_g of the softened interaction for a Plummer-equivalent softening eps.
constexpr double softening_support(double plummer_eps) { return kSupportPerPlummerEps * plummer_eps; }

/// Dimensionless potential W_phi(u), u = r / H_g in [0, 1].
constexpr double kernel_potential(double u) {
  const double u2 = u * u;
  return u2 * u2 * (((3.0 * u - 15.0) * u + 28.0) * u - 21.0) + 7.0 * u2 - 3.0;
}

/// Dimensionless force W_f(u) = W_phi'(u) / u, u = r / H_g in [0, 1].
constexpr double kernel_force(double u) {
  const double u2 = u * u;
  return u2 * (((21.0 * u - 90.0) * u + 140.0) * u - 84.0) + 14.0;
}

/// The softened pair interaction for one softening length; Gm is G times the source mass.
struct SofteningKernel {
  double H = 0;       // support H_g = 3 eps
  double H_inv = 0;   // 1 / H_g
  double H_inv3 = 0;  // 1 / H_g^3

  constexpr SofteningKernel() = default;
  explicit constexpr SofteningKernel(double plummer_eps)
      : H(softening_support(plummer_eps)),
        H_inv(plummer_eps > 0 ? 1.0 / H : 0.0),
        H_inv3(plummer_eps > 0 ? H_inv * H_inv * H_inv : 0.0) {}

  /// Specific potential at distance r from a source of mass m (Gm = G m).
  double potential(double r, double Gm) const {
    if (r >= H) return -Gm / r;
    return Gm * H_inv * kernel_potential(r * H_inv);
  }

  /// Factor f with a = -f r_vec (r_vec = x_target - x_source), at distance r.
  double force_factor(double r, double Gm) const {
    if (r >= H) return Gm / (r * r * r);
    return Gm * H_inv3 * kernel_force(r * H_inv);
  }

  /// Acceleration of a target at offset dx = x_target - x_source.
  Vec3 acceleration(const Vec3& dx, double Gm) const { return dx * (-force_factor(norm(dx), Gm)); }
};

/// Softened potential of a source of mass m at distance r (G m = Gm), Plummer-equivalent eps.
inline double softened_potential(double r, double Gm, double plummer_eps) {
  return SofteningKernel(plummer_eps).potential(r, Gm);
}

/// Softened acceleration of a target at offset dx = x_target - x_source (G m = Gm).
inline Vec3 softened_acceleration(const Vec3& dx, double Gm, double plummer_eps) {
  return SofteningKernel(plummer_eps).acceleration(dx, Gm);
}

}  // namespace arena::gravity
