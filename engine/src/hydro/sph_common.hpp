#pragma once
// Pieces shared by the SPH schemes (DU, DA, PU, ANARCHY-PU): the particle core they extend, the
// fixed Monaghan viscosity with the Balsara switch (docs/physics.md 2.0), the density-loop velocity
// estimates (1.5), the geometric drift of h and rho (3.2) and the thermal kick floor (3.3).
#include <algorithm>
#include <cmath>

#include "core/parameters.hpp"
#include "core/particle.hpp"
#include "hydro/pair_geometry.hpp"

namespace arena::sph {

constexpr double viscosity_beta = 3.0;  // const_viscosity_beta

// Fields of every SPH particle on top of the core. What only the density loop needs while it
// sums (sum m_j v_ij x grad W_i, d rho/dh, PU's d P-bar/dh) lives in its DensitySums, not here.
struct SphPart : PartCore {
  double P = 0;        // pressure used by the force (P-bar for PU)
  double c = 0;        // sound speed
  double balsara = 0;  // B_i (alpha premultiplied for the fixed-alpha schemes)
  double div_v = 0;
  double curl_v = 0;
};

// The density loop's sums over one particle's neighbours (sim/density_loop.hpp keeps them in a
// local object and hands them to the scheme's density_finish): rho with its self term, the
// velocity divergence and curl sums. Each scheme's DensitySums extends it with its own.
struct DensitySums {
  double rho = 0;
  double div_v = 0;
  Vec3 curl;  // sum m_j v_ij x grad W_i
};

struct ViscosityParams {
  double alpha = 0.8;
  static ViscosityParams read(ParameterFile& file, double default_alpha) {
    return {file.get_double("SPH.viscosity_alpha", default_alpha)};
  }
};

// x, rounded to a double where it stands: a product passed through it is not fused into the sum
// it feeds (-ffp-contract=fast makes a * b + c one rounding). Costs no instruction.
inline double rounded(double x) {
#if defined(__x86_64__)
  asm("" : "+x"(x));
#else
  volatile double held = x;
  x = held;
#endif
  return x;
}

// exp(x) with SWIFT's 4th-order series for small |x| (drift of h and rho).
inline double drift_factor(double x) {
  if (std::abs(x) < 0.2) return 1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x / 24.0)));
  return std::exp(x);
}

// The self term of rho (the sums start from it, as rho = m_i W_ii + sum_j m_j W_ij).
inline void density_self_common(DensitySums& s, const SphPart& p, double w0) { s.rho = p.m * w0; }

// Accumulates rho, div v and curl v of i from a gather neighbour j (docs/physics.md 1.5).
inline void density_pair_common(DensitySums& s, const SphPart& pi, const SphPart& pj, const DensityPair& pair) {
  s.rho += pj.m * pair.Wi.w;
  if (pair.r > 0) {
    const double factor = pj.m * pair.Wi.dw_dr / pair.r;  // grad_i W_i = factor/m_j * dx
    const Vec3 v_ij = pi.v - pj.v;
    s.div_v -= factor * dot(v_ij, pair.dx);
    s.curl += factor * cross(v_ij, pair.dx);
  }
}

inline void density_finish_common(SphPart& p, const DensitySums& s) {
  p.rho = s.rho;
  const double rho_inv = 1.0 / p.rho;
  p.div_v = s.div_v * rho_inv;
  p.curl_v = norm(s.curl) * rho_inv;
}

// Balsara switch (docs/physics.md 2.0): note + 1e-4 c/h, and h not H.
inline double balsara(const SphPart& p, double alpha) {
  const double abs_div = std::abs(p.div_v);
  const double denominator = abs_div + p.curl_v + 1e-4 * p.c / p.h;
  return denominator > 0 ? alpha * abs_div / denominator : 0.0;
}

// Viscous pair terms of docs/physics.md 2.0 for i, given both particles' B and the pair.
struct ViscousPair {
  double nu;     // >= 0
  double v_sig;  // c_i + c_j - beta mu_ij
};
// pj: the partner particle, or what the force loop packed of it (its c and rho).
template <class Partner>
inline ViscousPair viscosity(const SphPart& pi, const Partner& pj, const Vec3& v_ij, const ForcePair& pair,
                             double B_sum) {
  const double mu = std::min(dot(v_ij, pair.dx), 0.0) * pair.r_inv;
  const double v_sig = pi.c + pj.c - viscosity_beta * mu;
  const double nu = -0.5 * B_sum * mu * v_sig / (pi.rho + pj.rho);
  return {nu, v_sig};
}

// Drift of the geometric quantities: h <- h e^w, rho <- rho e^{-3w}, w = (dh/dt) dt / h.
// Returns e^{-3w} so that schemes can scale their own densities (P-bar) alike.
inline double drift_h_and_density(SphPart& p, double dt) {
  const double w = p.dh_dt * dt / p.h;
  p.h *= drift_factor(w);
  const double density_factor = drift_factor(-3.0 * w);
  p.rho *= density_factor;
  return density_factor;
}

// Thermal kick floor of docs/physics.md 3.3: the variable cannot fall by more than half in one kick,
// and never below zero (u_min = 0).
inline void kick_thermal(double& full, double rate, double dt) {
  full = std::max(full + rate * dt, 0.5 * full);
  if (full < 0) full = 0;
}

// The SPH CFL condition C_CFL 2 H / v_sig (docs/physics.md 2.0).
inline double cfl_timestep(const SphPart& p, double cfl, double kernel_gamma) {
  return p.v_sig > 0 ? cfl * 2.0 * kernel_gamma * p.h / p.v_sig : HUGE_VAL;
}

}  // namespace arena::sph
