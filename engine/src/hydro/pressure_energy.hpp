#pragma once
// Pressure-Energy SPH (Hopkins 2013; SWIFT "pressure-energy"; docs/physics.md 2.3) with the fixed
// Monaghan viscosity and Balsara switch. The smoothed pressure P-bar drives the force, and the
// "smoothed" sound speed c = sqrt(gamma P-bar / rho) (eq. 12, pitfall 6.1) drives v_sig and dt.
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "hydro/sph_common.hpp"
#include "io/output_field.hpp"

namespace arena {

struct PressureEnergyPart : sph::SphPart {
  double u = 0, u_full = 0, du_dt = 0;
  double gradh_F = 0;               // F_i of docs/physics.md 2.3: f_ij = 1 - F_i / (m_j u_j)
  bool pressure_follows_u = false;  // SPH.pressure_bar_drift: u_ratio, copied in prepare_force
};

namespace pu {

struct Params {
  sph::ViscosityParams viscosity;
  bool u_change_timestep = true;  // SWIFT@2019 |0.1 u / du/dt| condition (docs/physics.md 2.3)
  // SPH.pressure_bar_drift (docs/physics.md 2.3, "Drift"): "u_ratio" scales P-bar by u_new / u_old
  // in each drift as well as with rho, as SWIFT's PressureEnergy and AnarchyPU hydro_predict_extra
  // do; "density" scales it with rho only. Inactive particles keep P-bar from their last density
  // loop, so with "density" the u_i / P-bar_i of the force goes stale as u is predicted: the
  // 32^3 Sedov drifts -0.84 % (anarchy-pu) against +0.18 % (docs/anarchy_u_change.md).
  bool pressure_follows_u = true;
};

inline Params read_params(ParameterFile& file, double default_alpha, bool default_u_change) {
  Params params;
  params.viscosity = sph::ViscosityParams::read(file, default_alpha);
  params.u_change_timestep = file.get_bool("SPH.u_change_timestep", default_u_change);
  const std::string drift = file.get_string("SPH.pressure_bar_drift", "u_ratio");
  if (drift != "u_ratio" && drift != "density")
    throw InputError(file.path() + ": SPH.pressure_bar_drift must be u_ratio or density, not '" + drift + "'");
  params.pressure_follows_u = drift == "u_ratio";
  return params;
}

// The density loop's sums (sph::DensitySums) with P-bar / (gamma-1) and its h-derivative, which
// only F_i needs. (rho's h-derivative is not summed: F_i takes the number density's, ctx.dn_dh.)
struct DensitySums : sph::DensitySums {
  double P = 0, dP_dh = 0;
};
template <class Part>
DensitySums density_begin(const Part& p, double w0, double dw0_dh) {
  DensitySums s;
  sph::density_self_common(s, p, w0);
  s.P = p.m * p.u * w0;
  s.dP_dh = p.m * p.u * dw0_dh;
  return s;
}
// P-bar of eq. 8 from the neighbours' predicted u.
template <class Part>
void density_pair(DensitySums& s, const Part& pi, const Part& pj, const DensityPair& pair) {
  sph::density_pair_common(s, pi, pj, pair);
  s.P += pj.m * pj.u * pair.Wi.w;
  s.dP_dh += pj.m * pj.u * pair.Wi.dw_dh;
}
template <class Part>
void density_finish(Part& p, const DensitySums& s, const DensityContext& ctx) {
  sph::density_finish_common(p, s);
  p.P = s.P * (hydro_gamma - 1.0);
  const double dP_dh = s.dP_dh * (hydro_gamma - 1.0);
  // eq. 10: F_i = (h/(3n)) (gamma-1)^-1 dP/dh / [1 + (h/(3n)) dn/dh], with the guards of 1.5.
  const double bracket = p.h / (3.0 * ctx.n) * ctx.dn_dh;
  if (ctx.at_h_max || bracket < -0.9999)
    p.gradh_F = 0;
  else
    p.gradh_F = p.h / (3.0 * ctx.n) * dP_dh / (hydro_gamma - 1.0) / (1.0 + bracket);
}

template <class Part>
void update_sound_speed(Part& p) {
  p.c = p.rho > 0 && p.P > 0 ? std::sqrt(hydro_gamma * p.P / p.rho) : 0.0;
}

template <class Part>
void force_reset(Part& p) {
  p.a_hydro = {};
  p.du_dt = 0;
  p.dh_dt = 0;
}

// Pressure part of one side of the PU force pair; returns the pressure contribution to du_i/dt.
// Written as u_i (m_j u_j - F_i)/P_i so that u_j = 0 needs no division.
template <class Part>
void pressure_force(Part& pi, const Part& pj, const ForcePair& pair, const Vec3& v_ij) {
  constexpr double gm1_2 = (hydro_gamma - 1.0) * (hydro_gamma - 1.0);
  const double gi = pair.dWi_dr * pair.r_inv;
  const double gj = pair.dWj_dr * pair.r_inv;
  const double term_i = pi.P > 0 ? gm1_2 * pi.u * (pj.m * pj.u - pi.gradh_F) / pi.P : 0.0;
  const double term_j = pj.P > 0 ? gm1_2 * pj.u * (pi.m * pi.u - pj.gradh_F) * (pj.m / pi.m) / pj.P : 0.0;
  pi.a_hydro -= (term_i * gi + term_j * gj) * pair.dx;
  pi.du_dt += term_i * dot(v_ij, pair.dx) * gi;
  pi.dh_dt -= pj.m / pj.rho * dot(v_ij, pair.dx) * gi;
}

template <class Part>
void kick(Part& p, double dt) {
  p.v_full += (p.a_hydro + p.a_grav) * dt;
  sph::kick_thermal(p.u_full, p.du_dt, dt);
}

// The predicted u moves by du (floored at 0); P-bar follows it by the ratio (pressure_follows_u).
template <class Part>
void predict_u(Part& p, double du) {
  const double u_old = p.u;
  p.u = std::max(p.u + du, 0.0);
  if (p.pressure_follows_u && u_old > 0) p.P *= p.u / u_old;
}

// Drift: u from du/dt, rho and P-bar scaled geometrically, and P-bar by u_new / u_old unless
// SPH.pressure_bar_drift is "density" (docs/physics.md 2.3).
template <class Part>
void drift(Part& p, double dt) {
  p.v += (p.a_hydro + p.a_grav) * dt;
  const double density_factor = sph::drift_h_and_density(p, dt);
  p.P *= density_factor;
  predict_u(p, p.du_dt * dt);
  update_sound_speed(p);
}

template <class Part>
double u_change_timestep(const Part& p) {
  return p.du_dt != 0 ? std::abs(0.1 * p.u / p.du_dt) : HUGE_VAL;
}

}  // namespace pu

struct PressureEnergy {
  using Part = PressureEnergyPart;
  using Params = pu::Params;
  static constexpr std::string_view name = "pu";
  static constexpr std::string_view description = "Pressure-Energy SPH (Hopkins 2013), fixed viscosity";
  static constexpr bool has_gradient_loop = false;

  static Params read_params(ParameterFile& file) { return pu::read_params(file, 0.8, true); }
  static void init_from_ic(Part& p, double u) { p.u = p.u_full = u; }
  static void after_first_density(Part&) {}

  using DensitySums = pu::DensitySums;
  static DensitySums density_begin(Part& p, double w0, double dw0_dh) { return pu::density_begin(p, w0, dw0_dh); }
  static void density_pair(DensitySums& s, const Part& pi, const Part& pj, const DensityPair& pair) {
    pu::density_pair(s, pi, pj, pair);
  }
  static void density_finish(Part& p, const DensitySums& s, const DensityContext& ctx) {
    pu::density_finish(p, s, ctx);
  }

  static void prepare_force(Part& p, const Params& params, double) {
    p.pressure_follows_u = params.pressure_follows_u;
    pu::update_sound_speed(p);
    p.balsara = sph::balsara(p, params.viscosity.alpha);
  }
  static void force_reset(Part& p) {
    pu::force_reset(p);
    p.v_sig = p.c;
  }
  static void force_pair(Part& pi, const Part& pj, const ForcePair& pair, const Params&) {
    const Vec3 v_ij = pi.v - pj.v;
    pu::pressure_force(pi, pj, pair, v_ij);
    const auto visc = sph::viscosity(pi, pj, v_ij, pair, pi.balsara + pj.balsara);
    const double g_mean = 0.5 * (pair.dWi_dr + pair.dWj_dr) * pair.r_inv;
    pi.a_hydro -= (pj.m * visc.nu * g_mean) * pair.dx;
    pi.du_dt += 0.5 * pj.m * visc.nu * dot(v_ij, pair.dx) * g_mean;
    pi.v_sig = std::max(pi.v_sig, visc.v_sig);
  }
  static void end_force(Part& p) { p.dh_dt *= p.h / 3.0; }

  static double timestep(const Part& p, const Params& params, double cfl, double kernel_gamma) {
    double dt = sph::cfl_timestep(p, cfl, kernel_gamma);
    if (params.u_change_timestep) dt = std::min(dt, pu::u_change_timestep(p));
    return dt;
  }
  static void kick(Part& p, double dt) { pu::kick(p, dt); }
  static void reset_predicted(Part& p) {
    p.v = p.v_full;
    p.u = p.u_full;
  }
  static void drift(Part& p, double dt) { pu::drift(p, dt); }

  static double internal_energy(const Part& p) { return p.u; }
  static double pressure(const Part& p) { return p.P; }

  static std::vector<OutputField<Part>> output_fields() {
    return {
        {"VelocityDivergences", "Velocity divergence from the density loop", units::inverse_time, 1,
         [](const Part& p, double* out) { out[0] = p.div_v; }},
        {"BalsaraSwitch", "Balsara factor times the viscosity alpha", units::none, 1,
         [](const Part& p, double* out) { out[0] = p.balsara; }},
    };
  }
};

}  // namespace arena
