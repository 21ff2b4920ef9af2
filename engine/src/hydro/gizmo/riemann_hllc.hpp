#pragma once
// HLLC-family Riemann solvers of the GIZMO schemes (docs/physics.md §2.6, §2.7; SWIFT
// src/riemann/riemann_hllc.h):
// - riemann_flux_mfm: the MFM middle-state flux (F_m = 0, F_p = p* n, F_E = p* (S* + v_f.n)),
//   with the PVRS pressure p* and the HLLC contact speed S*.
// - riemann_flux_mfv: the full HLLC flux (Toro eq. 10.39) for MFV, with SWIFT@2019's variant of
//   the star-state correction as an option; vacuum uses the exact vacuum solution.
// Both take states in the face frame (velocities already boosted by -v_f) and return the lab-frame
// flux per unit area from left to right along the unit normal n (see riemann_common.hpp).
#include <cmath>

#include "hydro/gizmo/riemann_common.hpp"
#include "hydro/gizmo/riemann_vacuum.hpp"

namespace arena::gizmo {

/// Which star-state correction the MFV HLLC flux uses (PHYSICS §2.7, §7).
enum class HllcVariant {
  toro,       ///< normative: Toro eq. 10.39 (SWIFT@HEAD since commit 2b843e3f7)
  swift2019,  ///< SWIFT@2019: rho_K instead of rho*_K on the (S* - u_K) terms of U*_K - U_K
};

/// The wave estimates shared by the MFM and MFV fluxes (PHYSICS §2.6). Speeds are along n, in
/// the face frame.
struct WaveEstimates {
  double uL = 0, uR = 0;  ///< normal velocities w.n
  double aL = 0, aR = 0;  ///< sound speeds
  double pstar = 0;       ///< PVRS pressure, clamped at 0
  double qL = 1, qR = 1;  ///< shock factors
  double SL = 0, SR = 0;  ///< outer wave speeds
  double Sstar = 0;       ///< contact speed
};

/// a_K q_K, the speed of the K wave relative to u_K. q_K = sqrt(1 + c (p*/P_K - 1)) overflows when P_K
/// is a few hundred orders of magnitude below p* (a denormal face pressure next to gas the thermal
/// energy floor has halved at every kick: GIZMO-MFV's cold collapse, stress/README.md), and
/// a_K q_K = 0 x inf then made S* and the flux NaN. The same product written without dividing by
/// P_K, sqrt(gamma (P_K + c (p* - P_K)) / rho_K), is finite; it is used only where the usual form
/// is not, so every other face keeps its bits.
inline double shock_speed(double a, double q, double P, double rho, double pstar, double gamma) {
  const double speed = a * q;
  if (std::isfinite(speed)) return speed;
  const double shock_coeff = 0.5 * (gamma + 1.0) / gamma;
  return std::sqrt(gamma * (P + shock_coeff * (pstar - P)) / rho);
}

/// Wave estimates from the normal velocities and sound speeds of two non-vacuum states.
inline WaveEstimates wave_estimates(const RiemannState& L, const RiemannState& R, double uL, double uR, double aL,
                                    double aR, double gamma) {
  WaveEstimates w;
  w.uL = uL;
  w.uR = uR;
  w.aL = aL;
  w.aR = aR;
  // PVRS: p* = max(0, (P_L + P_R)/2 - (u_R - u_L)(rho_L + rho_R)(a_L + a_R)/8).
  const double ppvrs = 0.5 * (L.P + R.P) - 0.125 * (uR - uL) * (L.rho + R.rho) * (aL + aR);
  w.pstar = ppvrs > 0.0 ? ppvrs : 0.0;
  // q_K = 1 if p* <= P_K or P_K = 0, else sqrt(1 + (gamma+1)/(2 gamma) (p*/P_K - 1)).
  const double shock_coeff = 0.5 * (gamma + 1.0) / gamma;
  if (w.pstar > L.P && L.P > 0.0) w.qL = std::sqrt(1.0 + shock_coeff * (w.pstar / L.P - 1.0));
  if (w.pstar > R.P && R.P > 0.0) w.qR = std::sqrt(1.0 + shock_coeff * (w.pstar / R.P - 1.0));
  const double SLmuL = -shock_speed(aL, w.qL, L.P, L.rho, w.pstar, gamma);  // S_L - u_L
  const double SRmuR = shock_speed(aR, w.qR, R.P, R.rho, w.pstar, gamma);   // S_R - u_R
  w.SL = uL + SLmuL;
  w.SR = uR + SRmuR;
  const double den = L.rho * SLmuL - R.rho * SRmuR;  // = -(rho_L a_L q_L + rho_R a_R q_R) <= 0
  if (den < 0.0) {
    w.Sstar = (R.P - L.P + L.rho * uL * SLmuL - R.rho * uR * SRmuR) / den;
  } else {
    // Only when both sides are pressureless (a_L = a_R = 0) and colliding: the contact moves with
    // the momentum-weighted (delta-shock) speed. p* = 0 here, so the MFM flux vanishes anyway.
    const double sL = std::sqrt(L.rho), sR = std::sqrt(R.rho);
    w.Sstar = (sL * uL + sR * uR) / (sL + sR);
  }
  return w;
}

/// Wave estimates of two face-frame states along n. Assumes they are not vacuum (is_vacuum false).
inline WaveEstimates wave_estimates(const RiemannState& L, const RiemannState& R, const Vec3& n, double gamma) {
  return wave_estimates(L, R, dot(L.v, n), dot(R.v, n), sound_speed(L.rho, L.P, gamma), sound_speed(R.rho, R.P, gamma),
                        gamma);
}

/// GIZMO-MFM middle-state flux (PHYSICS §2.6; SWIFT riemann_solve_for_middle_state_flux).
/// Lab-frame result: F_m = 0, F_p = p* n, F_E = p* (S* + v_f.n) -- the de-boost of the face-frame
/// flux (0, p* n, p* S*). Vacuum (either density 0, or generated vacuum) gives a zero flux.
inline Flux riemann_flux_mfm(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f,
                             double gamma) {
  const double uL = dot(L.v, n);
  const double uR = dot(R.v, n);
  const double aL = sound_speed(L.rho, L.P, gamma);
  const double aR = sound_speed(R.rho, R.P, gamma);
  if (is_vacuum(L.rho, R.rho, uL, uR, aL, aR, gamma)) return {};
  const WaveEstimates w = wave_estimates(L, R, uL, uR, aL, aR, gamma);
  return {0.0, w.pstar * n, w.pstar * (w.Sstar + dot(v_f, n))};
}

namespace detail {

/// Face-frame HLLC flux from the side K (left or right) the face lies on: F_K, plus
/// S_K (U*_K - U_K) if the K wave has crossed the face (`add_star`).
inline Flux hllc_side_flux(const RiemannState& K, double uK, double SK, double Sstar, bool add_star, const Vec3& n,
                           double gamma, HllcVariant variant) {
  const double rho_u = K.rho * uK;
  const double rho_e = K.P / (gamma - 1.0) + 0.5 * K.rho * norm2(K.v);  // total energy density
  Flux f{rho_u, rho_u * K.v + K.P * n, uK * (rho_e + K.P)};
  if (!add_star) return f;
  const double SKmuK = SK - uK;
  const double SstarmuK = Sstar - uK;
  const double ratio = SKmuK / (SK - Sstar);  // rho*_K / rho_K; SK and S* straddle 0, so SK != S*
  const double rho_star = K.rho * ratio;
  const double drho = rho_star - K.rho;
  // U*_K - U_K, written without dividing by rho_K or (S_K - u_K) (finite when P_K = 0):
  Vec3 dmom = drho * K.v;
  double denergy = (ratio - 1.0) * rho_e;
  if (variant == HllcVariant::toro) {
    // Toro 10.39: momentum rho* [w + (S* - u) n], energy rho* [e + (S* - u)(S* + P/(rho (S - u)))]
    // and rho* P / (rho (S - u)) = P / (S - S*).
    dmom += rho_star * SstarmuK * n;
    denergy += SstarmuK * (rho_star * Sstar + K.P / (SK - Sstar));
  } else {
    // SWIFT@2019: rho_K in place of rho*_K on the (S* - u_K) terms (mass term unchanged).
    dmom += K.rho * SstarmuK * n;
    const double P_over_SmuK = SKmuK != 0.0 ? K.P / SKmuK : 0.0;  // P_K = 0 when S_K = u_K
    denergy += SstarmuK * (K.rho * Sstar + P_over_SmuK);
  }
  f.mass += SK * drho;
  f.momentum += SK * dmom;
  f.energy += SK * denergy;
  return f;
}

}  // namespace detail

/// GIZMO-MFV HLLC flux (PHYSICS §2.7): Toro eq. 10.39 in the face frame with the wave estimates of
/// §2.6, then de-boosted to the lab frame. Vacuum (either density 0, or generated vacuum) uses the
/// exact vacuum solution sampled at the face.
inline Flux riemann_flux_mfv(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f, double gamma,
                             HllcVariant variant = HllcVariant::toro) {
  const double uL = dot(L.v, n);
  const double uR = dot(R.v, n);
  const double aL = sound_speed(L.rho, L.P, gamma);
  const double aR = sound_speed(R.rho, R.P, gamma);
  if (is_vacuum(L.rho, R.rho, uL, uR, aL, aR, gamma)) {
    return riemann_flux_vacuum(L, R, n, v_f, gamma);
  }
  const WaveEstimates w = wave_estimates(L, R, uL, uR, aL, aR, gamma);
  const Flux f = w.Sstar >= 0.0 ? detail::hllc_side_flux(L, uL, w.SL, w.Sstar, w.SL < 0.0, n, gamma, variant)
                                : detail::hllc_side_flux(R, uR, w.SR, w.Sstar, w.SR > 0.0, n, gamma, variant);
  return deboost(f, v_f);
}

}  // namespace arena::gizmo
