#pragma once
// What the engine's loops hand to a scheme's pair functions, and the common per-particle context.
#include <cmath>

#include "core/vec3.hpp"
#include "kernels/kernels.hpp"

namespace arena {

constexpr double hydro_gamma = 5.0 / 3.0;  // ideal gas everywhere (docs/physics.md 1.1)

// Gather pair i <- j with r_ij < H_i. dx = x_i - x_j (nearest image).
struct DensityPair {
  Vec3 dx;
  double r;
  kernels::KernelValue Wi;  // W(r, h_i) and its derivatives
};

// Symmetric pair with r_ij < max(H_i, H_j); evaluated once for each active side, or once per
// pair for schemes with a PairShare (sim/force_loop.hpp).
struct ForcePair {
  Vec3 dx;  // x_i - x_j
  double r;
  double r_inv;
  double dWi_dr;  // dW(r, h_i)/dr, zero beyond H_i
  double dWj_dr;  // dW(r, h_j)/dr, zero beyond H_j
  double Wi, Wj;  // kernel values (the GIZMO face areas need them)
};

// The force pair's geometry: kernel values of both sides at the separation (Wi zero beyond
// H_i = sqrt(Hi2); Wj is zero beyond H_j by the kernel's support).
template <kernels::Kernel K>
inline ForcePair force_pair_geometry(const Vec3& dx, double r2, double hi_inv, double Hi2, double hj_inv) {
  const double r = std::sqrt(r2);
  const double r_inv = r > 0 ? 1.0 / r : 0.0;
  const auto wi = kernels::evaluate<K>(r, hi_inv);
  const bool inside = r2 < Hi2;
  const auto wj = kernels::evaluate<K>(r, hj_inv);
  return ForcePair{dx, r, r_inv, inside ? wi.dw_dr : 0.0, wj.dw_dr, inside ? wi.w : 0.0, wj.w};
}

// What the h solve leaves for a scheme's end of density.
struct DensityContext {
  double n;  // kernel-weighted number density incl. self
  double dn_dh;
  bool at_h_max;         // h > 0.9999 h_max: grad-h terms are switched off (docs/physics.md 1.5)
  double density_h = 0;  // the h of n and of the kernel values (HSolveResult::density_h); 0: p.h
};

}  // namespace arena
