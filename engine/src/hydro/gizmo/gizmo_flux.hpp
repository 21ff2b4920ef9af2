#pragma once
// The GIZMO force (flux) pair (docs/physics.md 2.5 "Force (flux) loop", steps 1-7; SWIFT@2019
// hydro_iact.h runner_iact_fluxes_common, hydro_gradients.h hydro_gradients_predict): signal
// speed, h rate, effective face area, face position and velocity, reconstruction with the face
// limiter, boost, Riemann flux, and the accumulation for particle i (one-sided: the engine calls
// it for each active side).
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "hydro/gizmo/gizmo_common.hpp"
#include "hydro/gizmo/slope_limiters.hpp"

namespace arena::gizmo {

// Ratio beyond which the face weights use the h-weighted mean volume (GIZMO_VOLUME_CORRECTION:
// 1.5 x hydro_dimension).
constexpr double volume_ratio_limit = 4.5;

// Effective face area A_ij (eq. 7 of the SWIFT GIZMO notes); points from i to j.
inline Vec3 face_area(const GizmoPart& pi, const GizmoPart& pj, const ForcePair& pair) {
  const double Vi = pi.volume, Vj = pj.volume;
  if (well_behaved(pi) && well_behaved(pj)) {
    double Xi = Vi, Xj = Vj;
    const double V_min = std::min(Vi, Vj);
    if (V_min > 0 && std::abs(Vi - Vj) / V_min > volume_ratio_limit) Xi = Xj = (Vi * pj.h + Vj * pi.h) / (pi.h + pj.h);
    // A = -[X_i B_i x_ij W_i + X_j B_j x_ij W_j] with x_ij = x_i - x_j.
    return -(Xi * pair.Wi * (pi.B * pair.dx) + Xj * pair.Wj * (pj.B * pair.dx));
  }
  // SPH face: -(V_i^2 dW_i/dr + V_j^2 dW_j/dr)(x_j - x_i)/r.
  return ((Vi * Vi * pair.dWi_dr + Vj * Vj * pair.dWj_dr) * pair.r_inv) * pair.dx;
}

// Reconstructed primitives of both sides at the face (step 5), with the face limiter and the
// rescue of unphysical states.
struct FaceStates {
  std::array<double, n_primitives> left, right;
};

inline FaceStates reconstruct(const GizmoPart& pi, const GizmoPart& pj, const Vec3& xf_minus_xi,
                              const Vec3& xf_minus_xj, double r_inv, bool face_limiter) {
  FaceStates s;
  const double ratio_i = norm(xf_minus_xi) * r_inv, ratio_j = norm(xf_minus_xj) * r_inv;
  for (int k = 0; k < n_primitives; ++k) {
    const double phi_i = primitive(pi, k), phi_j = primitive(pj, k);
    const double mid_i = phi_i + dot(pi.gradient[k], xf_minus_xi);
    const double mid_j = phi_j + dot(pj.gradient[k], xf_minus_xj);
    if (face_limiter) {
      const FaceBounds bounds = face_limiter_bounds(phi_i, phi_j);
      s.left[k] = limit_face_value(phi_i, phi_j, mid_i, ratio_i, bounds);
      s.right[k] = limit_face_value(phi_j, phi_i, mid_j, ratio_j, bounds);
    } else {
      s.left[k] = mid_i, s.right[k] = mid_j;
    }
  }
  for (auto* W : {&s.left, &s.right}) {
    Vec3 v{(*W)[1], (*W)[2], (*W)[3]};
    rescue((*W)[0], v, (*W)[4]);
    (*W)[1] = v.x, (*W)[2] = v.y, (*W)[3] = v.z;
  }
  return s;
}

// Thermal-energy change of a particle receiving `sign` x the flux F (sign -1 for i, +1 for j):
// sign (F_E - u.F_p + |u|^2 F_m / 2), which converts the total-energy flux to thermal energy.
inline double thermal_energy_flux(const Flux& F, const Vec3& u) {
  return F.energy - dot(u, F.momentum) + 0.5 * norm2(u) * F.mass;
}

// What active partners' evaluations left for a particle (the flux is antisymmetric: A_ji = -A_ij
// swaps the Riemann states, so one solve serves both sides). Sums over pairs, added to the
// particle's own rates by receive_flux. The conservative exchange keeps no rates (its kick and
// drift read none), so there dm, dp and dE hold the fluxes integrated over min(dt_i, dt_j), also
// for inactive partners (flux_pair's idle_share). One per particle and work block of the force
// loop, whose touched pages were GIZMO's largest holder of memory at Sod 73 728 particles: MFM's
// (no mass flux) is 48 bytes, MFV's 80 (120 with the exchange's own fields before).
struct FluxShare {
  double v_sig = 0;  // largest pair signal speed
  double dh = 0;     // h-rate terms, before end_force's h/3
  Vec3 dp;           // + F_p
  double dE = 0;     // + (F_E - u.F_p + |u|^2 F_m / 2)
};
struct MassFluxShare : FluxShare {
  double dm = 0;      // + F_m
  Vec3 mass_flux_dx;  // + F_m x_ij (MFV gravity work term; a rate in both modes)
};
template <class Policy>
using FluxShareOf = std::conditional_t<Policy::mass_flux, MassFluxShare, FluxShare>;
static_assert(sizeof(FluxShare) == 48 && sizeof(MassFluxShare) == 80);

// The flux pair for i and, when `share` is given (j active), j's part of it, added to `share`. Policy supplies
// the Riemann flux, whether mass flows (MFV) and the velocity u of the energy conversion
// (particle v for MFM, fluid w for MFV). In the conservative exchange, `idle_share` (j inactive)
// receives j's time-integrated part, which the force loop adds to j in block order
// (receive_exchange); without it, an inactive j gets nothing (a one-sided evaluation).
template <class Policy>
void flux_pair(GizmoPart& pi, const GizmoPart& pj, const ForcePair& pair, const Params& params,
               FluxShareOf<Policy>* share = nullptr, FluxShareOf<Policy>* idle_share = nullptr) {
  // 1. Signal speed for the time step.
  const double c_sum = (pi.rho > 0 && pj.rho > 0) ? pi.c + pj.c : 0.0;
  const double w_dot_dx = dot(pi.w - pj.w, pair.dx);
  const double v_dot_dx = dot(pi.v - pj.v, pair.dx);
  double d = w_dot_dx;
  if constexpr (Policy::mass_flux) d = std::min(d, v_dot_dx);
  const double v_sig = c_sum - 3.0 * std::min(0.0, d) * pair.r_inv;
  pi.v_sig = std::max(pi.v_sig, v_sig);

  // 2. h rate, SPH form of the divergence of the PARTICLE velocities (SWIFT's dvdr uses p->v):
  // h follows the particles, which move with v, not with the fluid velocity w that the drift
  // predicts between kicks (the two differ by the flux rates' dp/dt / m times the time since the
  // kick). Scaled by h/3 in end_force.
  if (pj.rho > 0) pi.dh_dt -= pj.m / pj.rho * v_dot_dx * pair.dWi_dr * pair.r_inv;
  if (share) {
    share->v_sig = std::max(share->v_sig, v_sig);
    if (pi.rho > 0) share->dh += pi.m / pi.rho * v_dot_dx * pair.dWj_dr * pair.r_inv;
  }

  // 3. Face area and normal.
  const Vec3 A = face_area(pi, pj, pair);
  const double A_norm = norm(A);
  if (!(A_norm > 0)) return;
  const Vec3 n = A * (1.0 / A_norm);

  // 4. Face position and velocity (particle velocities).
  const double fi = pi.h / (pi.h + pj.h);
  const Vec3 xf_minus_xi = -fi * pair.dx;
  const Vec3 xf_minus_xj = xf_minus_xi + pair.dx;
  const Vec3 v_f = pi.v - fi * (pi.v - pj.v);

  // 5.-6. Reconstruct, boost to the face frame, solve, de-boost, times |A|.
  const FaceStates s = reconstruct(pi, pj, xf_minus_xi, xf_minus_xj, pair.r_inv, params.face_limiter);
  const RiemannState L{s.left[0], Vec3{s.left[1], s.left[2], s.left[3]} - v_f, s.left[4]};
  const RiemannState R{s.right[0], Vec3{s.right[1], s.right[2], s.right[3]} - v_f, s.right[4]};
  const Flux F = Policy::flux(L, R, n, v_f, params) * A_norm;

  // 7. Accumulate the rates of i (F counts from i to j).
  const Vec3& u_i = Policy::mass_flux ? pi.w : pi.v;
  const Vec3& u_j = Policy::mass_flux ? pj.w : pj.v;
  const double dE_i = thermal_energy_flux(F, u_i);
  const double dE_j = share ? thermal_energy_flux(F, u_j) : 0.0;
  if constexpr (Policy::mass_flux) {
    pi.mass_flux_dx += F.mass * pair.dx;
    if (share) share->mass_flux_dx += F.mass * pair.dx;
  }
  if (!params.conservative_flux_exchange) {
    pi.dm_dt -= F.mass;
    pi.dp_dt -= F.momentum;
    pi.dE_dt -= dE_i;
    if (share) {
      if constexpr (Policy::mass_flux) share->dm += F.mass;
      share->dp += F.momentum;
      share->dE += dE_j;
    }
    return;
  }

  // HEAD conservative exchange: integrate over min(dt_i, dt_j) and give an inactive j its share.
  const bool j_active = pj.flux_dt >= 0;
  const double dt = j_active ? std::min(pi.flux_dt, pj.flux_dt) : pi.flux_dt;
  if constexpr (Policy::mass_flux) pi.exchange_m -= F.mass * dt;
  for (int a = 0; a < 3; ++a) pi.exchange_p[a] -= F.momentum[a] * dt;
  pi.exchange_E -= dE_i * dt;
  if (share) {
    if constexpr (Policy::mass_flux) share->dm += F.mass * dt;
    share->dp += F.momentum * dt;
    share->dE += dE_j * dt;
  }
  if (!j_active && dt != 0 && idle_share) {
    if constexpr (Policy::mass_flux) idle_share->dm += F.mass * dt;
    idle_share->dp += F.momentum * dt;
    idle_share->dE += thermal_energy_flux(F, u_j) * dt;
  }
}

// Adds what the partners left to a particle's rates (or to its exchanged sums) and clears the
// share for the next loop.
template <class Policy>
void receive_flux(GizmoPart& p, FluxShareOf<Policy>& share) {
  p.v_sig = std::max(p.v_sig, share.v_sig);
  p.dh_dt -= share.dh;
  if constexpr (Policy::mass_flux) p.mass_flux_dx += share.mass_flux_dx;
  if (p.exchange_mode) {
    if constexpr (Policy::mass_flux) p.exchange_m += share.dm;
    for (int a = 0; a < 3; ++a) p.exchange_p[a] += share.dp[a];
    p.exchange_E += share.dE;
  } else {
    if constexpr (Policy::mass_flux) p.dm_dt += share.dm;
    p.dp_dt += share.dp;
    p.dE_dt += share.dE;
  }
  share = {};
}

// An inactive particle's part of the conservative exchange (flux_pair's idle_share), added to the
// sums its kick2 applies; the share is cleared for the next loop.
template <class Policy>
void receive_exchange(GizmoPart& p, FluxShareOf<Policy>& share) {
  if constexpr (Policy::mass_flux) p.exchange_m += share.dm;
  for (int a = 0; a < 3; ++a) p.exchange_p[a] += share.dp[a];
  p.exchange_E += share.dE;
  share = {};
}

}  // namespace arena::gizmo
