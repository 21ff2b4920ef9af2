#pragma once
// What the engine's loops hand to a scheme's pair functions, and the common per-particle context.
#include "core/vec3.hpp"
#include "kernels/kernels.hpp"

namespace arena {

constexpr double hydro_gamma = 5.0 / 3.0;  // ideal gas everywhere (PHYSICS.md 1.1)

// Gather pair i <- j with r_ij < H_i. dx = x_i - x_j (nearest image).
struct DensityPair {
  Vec3 dx;
  double r;
  kernels::KernelValue Wi;  // W(r, h_i) and its derivatives
};

// Symmetric pair with r_ij < max(H_i, H_j); evaluated once for each active side, or once per
// pair for schemes with a PairShare (sim/simulation_symmetric_force.hpp).
struct ForcePair {
  Vec3 dx;  // x_i - x_j
  double r;
  double r_inv;
  double dWi_dr;  // dW(r, h_i)/dr, zero beyond H_i
  double dWj_dr;  // dW(r, h_j)/dr, zero beyond H_j
  double Wi, Wj;  // kernel values (the GIZMO face areas need them)
};

// What the h solve leaves for a scheme's end of density.
struct DensityContext {
  double n;  // kernel-weighted number density incl. self
  double dn_dh;
  bool at_h_max;  // h was capped at h_max: grad-h terms are switched off (PHYSICS.md 1.5)
};

}  // namespace arena
