#pragma once
// ANARCHY-PU (SWIFT "anarchy-pu"; docs/physics.md 2.4): Pressure-Energy SPH (2.3) with a per-particle
// viscosity alpha driven by a simplified Cullen & Dehnen shock indicator (the time derivative of
// div v over the particle's own step), the Balsara switch, and Price (2008) thermal diffusion with
// its own switch alpha_D. The PU machinery (P-bar, grad-h factor, pressure force, kick, drift) is
// shared through the pu:: helpers; everything ANARCHY adds lives in AnarchyPuPart only.
//
// Loops: density -> gradient (gather: v_sig and the Laplacian of u) -> prepare_force (Balsara,
// switch updates) -> force (symmetric).
#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "hydro/pressure_energy.hpp"
#include "hydro/sph_common.hpp"
#include "io/output_field.hpp"
#include "kernels/kernels.hpp"

namespace arena {

struct AnarchyPuPart : PressureEnergyPart {
  // The two switches copied from the parameters (prepare_force), declared first: they take the
  // tail padding of PressureEnergyPart (after its bool), not 8 bytes each at the end.
  bool diffusion_exchange_mode = false;    // SPH.diffusion_conservative_exchange
  bool pressure_bar_follows_kick = false;  // SPH.pressure_bar_kick: self
  // Persist across steps (docs/physics.md 3.2, "must be kept"). alpha < 0 means "not yet initialised
  // from the parameters" (init_from_ic has no access to them); prepare_force sets it on the first
  // evaluation.
  double alpha = -1;      // viscosity alpha_i
  double alpha_D = 0;     // diffusion alpha_D,i
  double div_v_prev = 0;  // (div v) at the particle's previous prepare_force (eqs. 13-14)
  // Gradient loop results: PartCore::v_sig is its max(2 c_i, max_j [c_i + c_j - 3 mu_ij]) over
  // r < H_i (the time step's and the force loop's signal velocity; no other loop writes it), and
  double laplace_u = 0;  // 2 sum_j (m_j/rho_j)(u_i - u_j) dW_i/dr / r
  // Conservative diffusion exchange (SPH.diffusion_conservative_exchange, docs/anarchy_u_change.md):
  // the diffusion rate of the latest force loop (for the drift's prediction of u), the exchange
  // integrated over each pair's common step, applied once at kick2, and the step being closed
  // (set in prepare_force, -1 once kick2 has applied the exchange: "inactive"). An inactive
  // particle's shares from its active neighbours reach it through the force loop's InactiveShare
  // arrays (sim/force_loop.hpp), added in a fixed order whatever the thread count.
  double du_dt_diffusion = 0;
  double diffusion_exchange = 0;
  double diffusion_dt = -1;
  // SPH.pressure_bar_kick (docs/physics.md 2.4, "P-bar at kick2"): how P-bar, dP-bar/dh and F_i move
  // with the particle's own u, from the density loop's self term: d P-bar / d u_i = (gamma-1) m_i W_ii.
  double P_self_weight = 0;      // (gamma - 1) m_i W(0, h_i)
  double dP_dh_self_weight = 0;  // (gamma - 1) m_i dW(0, h_i)/dh
  double gradh_F_per_dP_dh = 0;  // F_i / (dP-bar/dh): h/(3n) / ((gamma-1)(1 + h/(3n) dn/dh)), 0 when guarded
};

namespace anarchy {

struct Params {
  pu::Params pu;  // pu.viscosity.alpha is the *initial* alpha here
  double alpha_max = 2.0;
  double alpha_min = 0.0;
  double viscosity_length = 0.25;  // ell: decay time tau = H / (ell c)
  double diffusion_alpha_initial = 0.0;
  double diffusion_beta = 0.01;
  double diffusion_alpha_max = 1.0;
  double diffusion_alpha_min = 0.0;
  double kernel_gamma = kernels::WendlandC2::gamma;  // H = gamma_K h in the switches
  // Each pair's diffusion exchange integrated over min(dt_i, dt_j) and applied once to both sides
  // (an inactive partner gets its share from the active one): Sum_i m_i u_i is conserved with
  // individual time steps, which SWIFT's rate form (each side's rate times its own step) is not.
  bool diffusion_exchange = true;
  // SPH.diffusion_speed (docs/physics.md 2.4): v_D = max(c_i + c_j + mu_ij, 0) ("mu", SWIFT@HEAD),
  // or SWIFT@2019's max(c_i + c_j + v_ij . x_ij, 0) ("swift2019", the code the paper ran: a
  // velocity plus a velocity times a length, fixed since).
  bool diffusion_speed_2019 = false;
  // SPH.viscosity_signal_speed (docs/physics.md 2.4): the viscosity's v_sig is the mean of the two
  // gradient-loop neighbourhood maxima ("gradient_max", SWIFT's AnarchyPU runner_iact_force) or
  // the pair's own c_i + c_j - 3 mu_ij ("pair", PU's form). Measured on Noh: stress/README.md.
  bool viscosity_pair_speed = false;
  // SPH.pressure_bar_kick (docs/physics.md 2.4, "P-bar at kick2"): when kick2 resets the predicted u
  // to u_full, P-bar's self term follows ("self", default), or P-bar keeps the density loop's value
  // ("keep", SWIFT's hydro_reset_predicted_values).
  bool pressure_bar_self_kick = true;
};

// gamma_K of the kernel named in Scheme.kernel (the switches need H, prepare_force only gets h).
inline double kernel_gamma_for(const std::string& name) {
  if (name == kernels::CubicSpline::name) return kernels::CubicSpline::gamma;
  if (name == kernels::QuinticSpline::name) return kernels::QuinticSpline::gamma;
  if (name == kernels::WendlandC2::name) return kernels::WendlandC2::gamma;
  throw InputError("Scheme.kernel '" + name + "' is not a known kernel (anarchy-pu)");
}

// The switch update of docs/physics.md 2.4, steps 1-6, for a particle whose B, c, v_sig (the gradient loop's) and
// laplace_u are current. dt is the particle's current (ending) step, 0 on the first evaluation.
template <class Part>
void update_switches(Part& p, const Params& params, double dt) {
  const double H = params.kernel_gamma * p.h;
  const double H_inv = 1.0 / H;
  // 1. (div v)-dot over the particle's own step; 0 when dt = 0.
  const double div_v_dot = dt > 0 ? (p.div_v - p.div_v_prev) / dt : 0.0;
  p.div_v_prev = p.div_v;
  // 2-3. Shock indicator and local alpha (v_sig^2 / 4: SWIFT's v_sig is a sum of two speeds).
  const double S = H * H * std::max(0.0, -div_v_dot);
  const double denominator = S + 0.25 * p.v_sig * p.v_sig;
  const double alpha_loc = denominator > 0 ? params.alpha_max * S / denominator : 0.0;
  // 4. Rise at once, or decay towards alpha_loc on tau = H / (ell c).
  if (alpha_loc > p.alpha)
    p.alpha = alpha_loc;
  else
    p.alpha = alpha_loc + (p.alpha - alpha_loc) * std::exp(-params.viscosity_length * p.c * dt * H_inv);
  // 5.
  p.alpha = std::max(p.alpha, params.alpha_min);
  // 6. Diffusion switch: source beta_D H lap(u)/sqrt(u) (signed), decay at rate v_sig / H.
  const double source = p.u > 0 ? params.diffusion_beta * H * p.laplace_u / std::sqrt(p.u) : 0.0;
  const double dalpha_D_dt = source - (p.alpha_D - params.diffusion_alpha_min) * p.v_sig * H_inv;
  p.alpha_D = std::clamp(p.alpha_D + dalpha_D_dt * dt, params.diffusion_alpha_min, params.diffusion_alpha_max);
}

}  // namespace anarchy

struct AnarchyPu : PressureEnergy {
  using Part = AnarchyPuPart;
  using Params = anarchy::Params;
  static constexpr std::string_view name = "anarchy-pu";
  static constexpr std::string_view description =
      "ANARCHY-PU: Pressure-Energy SPH with variable viscosity and thermal diffusion switches";
  static constexpr bool has_gradient_loop = true;

  static Params read_params(ParameterFile& file) {
    Params params;
    // SPH.viscosity_alpha (initial) and SPH.u_change_timestep, off as in SWIFT@HEAD: with it on, the
    // Sedov front drives dt below dt_min, through a large and correctly positive du/dt (diffusion
    // and viscous heating of cold gas next to a 1e7 x hotter neighbour; docs/anarchy_u_change.md).
    params.pu = pu::read_params(file, 0.1, false);
    params.alpha_max = file.get_double("SPH.viscosity_alpha_max", params.alpha_max);
    params.alpha_min = file.get_double("SPH.viscosity_alpha_min", params.alpha_min);
    params.viscosity_length = file.get_double("SPH.viscosity_length", params.viscosity_length);
    params.diffusion_alpha_initial = file.get_double("SPH.diffusion_alpha", params.diffusion_alpha_initial);
    params.diffusion_beta = file.get_double("SPH.diffusion_beta", params.diffusion_beta);
    params.diffusion_alpha_max = file.get_double("SPH.diffusion_alpha_max", params.diffusion_alpha_max);
    params.diffusion_alpha_min = file.get_double("SPH.diffusion_alpha_min", params.diffusion_alpha_min);
    params.diffusion_exchange = file.get_bool("SPH.diffusion_conservative_exchange", params.diffusion_exchange);
    const std::string speed = file.get_string("SPH.diffusion_speed", "mu");
    if (speed != "mu" && speed != "swift2019")
      throw InputError(file.path() + ": SPH.diffusion_speed must be mu or swift2019, not '" + speed + "'");
    params.diffusion_speed_2019 = speed == "swift2019";
    const std::string v_sig = file.get_string("SPH.viscosity_signal_speed", "gradient_max");
    if (v_sig != "gradient_max" && v_sig != "pair")
      throw InputError(file.path() + ": SPH.viscosity_signal_speed must be gradient_max or pair, not '" + v_sig + "'");
    params.viscosity_pair_speed = v_sig == "pair";
    const std::string kick = file.get_string("SPH.pressure_bar_kick", "self");
    if (kick != "self" && kick != "keep")
      throw InputError(file.path() + ": SPH.pressure_bar_kick must be self or keep, not '" + kick + "'");
    params.pressure_bar_self_kick = kick == "self";
    // Same key and default as RunConfig::kernel (which has already read it), so the value agrees.
    params.kernel_gamma = anarchy::kernel_gamma_for(file.get_string("Scheme.kernel", "wendland-c2"));
    if (params.alpha_min > params.alpha_max || params.diffusion_alpha_min > params.diffusion_alpha_max)
      throw InputError(file.path() + ": SPH viscosity/diffusion alpha_min must not exceed alpha_max");
    return params;
  }

  static void init_from_ic(Part& p, double u) {
    p.u = p.u_full = u;
    p.alpha = -1;  // set from the parameters at the first prepare_force
    p.div_v_prev = 0;
  }
  static void after_first_density(Part&) {}

  using DensitySums = pu::DensitySums;
  static DensitySums density_begin(Part& p, double w0, double dw0_dh) {
    p.P_self_weight = (hydro_gamma - 1.0) * p.m * w0;
    p.dP_dh_self_weight = (hydro_gamma - 1.0) * p.m * dw0_dh;
    return pu::density_begin(p, w0, dw0_dh);
  }
  static void density_pair(DensitySums& s, const Part& pi, const Part& pj, const DensityPair& pair) {
    pu::density_pair(s, pi, pj, pair);
  }
  // c from the fresh P-bar and rho now, because the gradient loop (before prepare_force) reads it.
  static void density_finish(Part& p, const DensitySums& s, const DensityContext& ctx) {
    pu::density_finish(p, s, ctx);
    pu::update_sound_speed(p);
    // pu::density_finish's F_i, per unit of dP-bar/dh (the same guards).
    const double bracket = p.h / (3.0 * ctx.n) * ctx.dn_dh;
    p.gradh_F_per_dP_dh =
        ctx.at_h_max || bracket < -0.9999 ? 0.0 : p.h / (3.0 * ctx.n) / ((hydro_gamma - 1.0) * (1.0 + bracket));
  }

  // Gradient loop (gather, r < H_i): reads pj's c, u, m, rho, v (none written by this loop); the
  // sums stay local until the end (a store into pi could alias pj's fields).
  struct GradientSums {
    double v_sig_grad, laplace_u;
  };
  // What the gradient loop reads of a neighbour, packed into one cache line.
  struct GradientSource {
    Vec3 v;
    double c, m_over_rho, u;
  };
  static GradientSource gradient_source(const Part& p) { return {p.v, p.c, p.m / p.rho, p.u}; }
  static GradientSums gradient_begin(Part& p) { return {2.0 * p.c, 0.0}; }
  static void gradient_pair(GradientSums& s, const Part& pi, const GradientSource& pj, const DensityPair& pair) {
    if (!(pair.r > 0)) return;
    const double r_inv = 1.0 / pair.r;
    const double mu = std::min(dot(pi.v - pj.v, pair.dx), 0.0) * r_inv;
    s.v_sig_grad = std::max(s.v_sig_grad, pi.c + pj.c - sph::viscosity_beta * mu);
    s.laplace_u += 2.0 * pj.m_over_rho * (pi.u - pj.u) * pair.Wi.dw_dr * r_inv;  // = 2 m_j / rho_j, exactly
  }
  static void gradient_finish(Part& p, const GradientSums& s) {
    p.v_sig = s.v_sig_grad;
    p.laplace_u = s.laplace_u;
  }

  static void prepare_force(Part& p, const Params& params, double dt_current) {
    if (p.alpha < 0) {  // first evaluation: the initial switches of the parameter file
      p.alpha = params.pu.viscosity.alpha;
      p.alpha_D = params.diffusion_alpha_initial;
    }
    p.pressure_follows_u = params.pu.pressure_follows_u;
    p.pressure_bar_follows_kick = params.pressure_bar_self_kick;
    p.balsara = sph::balsara(p, 1.0);  // without alpha (docs/physics.md 2.4)
    anarchy::update_switches(p, params, dt_current);
    p.diffusion_exchange_mode = params.diffusion_exchange;
    if (p.diffusion_exchange_mode) p.diffusion_dt = dt_current;
  }

  static void force_reset(Part& p) {
    pu::force_reset(p);
    p.du_dt_diffusion = 0;
  }

  // An inactive partner's part of the pair's diffusion exchange (conservative exchange mode).
  using InactiveShare = double;

  // One side of the symmetric force pair: PU pressure force, switched viscosity with the mean
  // gradient-loop signal velocity, and thermal diffusion (docs/physics.md 2.4, "Force loop").
  // pj_share: where an inactive pj's part of the diffusion exchange goes (receive_inactive).
  static void force_pair(Part& pi, const Part& pj, const ForcePair& pair, const Params& params, double& pj_share) {
    const Vec3 v_ij = pi.v - pj.v;
    pu::pressure_force(pi, pj, pair, v_ij);
    const double dvdx = dot(v_ij, pair.dx);
    const double mu = std::min(dvdx, 0.0) * pair.r_inv;
    const double rho_sum_inv = 1.0 / (pi.rho + pj.rho);
    const double v_sig_mean =
        params.viscosity_pair_speed ? pi.c + pj.c - sph::viscosity_beta * mu : 0.5 * (pi.v_sig + pj.v_sig);
    const double nu = -0.25 * (pi.alpha + pj.alpha) * (pi.balsara + pj.balsara) * mu * v_sig_mean * rho_sum_inv;
    const double dW_sum = pair.dWi_dr + pair.dWj_dr;
    const double g_mean = 0.5 * dW_sum * pair.r_inv;
    pi.a_hydro -= (pj.m * nu * g_mean) * pair.dx;
    const double v_D = std::max(pi.c + pj.c + (params.diffusion_speed_2019 ? dvdx : mu), 0.0);
    const double alpha_D_mean = 0.5 * (pi.alpha_D + pj.alpha_D);
    const double du_diffusion = pj.m * alpha_D_mean * v_D * (pi.u - pj.u) * dW_sum * rho_sum_inv;
    pi.du_dt += pj.m * 0.5 * nu * dvdx * g_mean;
    if (!params.diffusion_exchange) {
      pi.du_dt += du_diffusion;
    } else {
      // The pair's exchange over the common part of the two steps; m_i du_i = -m_j du_j exactly.
      pi.du_dt_diffusion += du_diffusion;
      const bool j_active = pj.diffusion_dt >= 0;
      const double dt = j_active ? std::min(pi.diffusion_dt, pj.diffusion_dt) : pi.diffusion_dt;
      pi.diffusion_exchange += du_diffusion * dt;
      if (!j_active && dt != 0) pj_share -= du_diffusion * dt * (pi.m / pj.m);
    }
  }
  static void receive_inactive(Part& p, double& share) {
    if (share == 0) return;  // untouched (the page stays unmapped)
    p.diffusion_exchange += share;
    share = 0;
  }
  static void end_force(Part& p) { p.dh_dt *= p.h / 3.0; }

  // SWIFT@2019's |0.1 u / (du/dt)| with the whole du/dt, diffusion included.
  static double u_change_timestep(const Part& p) {
    const double rate = p.du_dt + p.du_dt_diffusion;
    return rate != 0 ? std::abs(0.1 * p.u / rate) : HUGE_VAL;
  }

  static double timestep(const Part& p, const Params& params, double cfl, double kernel_gamma) {
    double dt = sph::cfl_timestep(p, cfl, kernel_gamma);  // p.v_sig = gradient-loop v_sig
    if (params.pu.u_change_timestep) dt = std::min(dt, u_change_timestep(p));
    return dt;
  }
  // Kick: PU's, then (exchange mode, kick2 closing a step) the diffusion exchanged over that step,
  // with PU's "lose at most half" floor.
  static void kick(Part& p, double dt) {
    pu::kick(p, dt);
    if (p.diffusion_exchange_mode && p.diffusion_dt >= 0) {
      p.u_full = std::max(p.u_full + p.diffusion_exchange, 0.5 * p.u_full);
      p.diffusion_exchange = 0;
      p.diffusion_dt = -1;
    }
  }
  // Kick2 resets the predicted u to u_full, which holds the second half-kick and (exchange mode) the
  // whole step's diffusion exchange: a jump the drift did not predict, up to 6e5 x u for cold gas
  // heated by a hot neighbour over a long step (sedov-hard). P-bar, from the density loop just run
  // with the predicted u, then follows through its self term (the exact change of eq. 8 with the
  // neighbours' u fixed), so that u_i / P-bar_i in the neighbours' forces stays below
  // 1 / ((gamma-1) m_i W_ii) until the next density loop (docs/physics.md 2.4, "P-bar at kick2").
  static void reset_predicted(Part& p) {
    const double du = p.u_full - p.u;
    PressureEnergy::reset_predicted(p);
    if (!p.pressure_bar_follows_kick || du == 0) return;
    // A kick loses at most half of u (docs/physics.md 3.3) and the self term is at most P-bar, so
    // P-bar loses at most half; the bound only guards rounding.
    p.P = std::max(p.P + p.P_self_weight * du, 0.5 * p.P);
    // F_i follows dP-bar/dh's self term (dP-bar/dh itself is needed nowhere after the density loop),
    // the product rounded before the sum: so it was while dP-bar/dh was a field, updated beside F_i
    // in one SIMD add (GCC's SLP), and fused F_i would change in its last bit.
    const double d_dP_dh = p.dP_dh_self_weight * du;
    p.gradh_F += sph::rounded(p.gradh_F_per_dP_dh * d_dP_dh);
    pu::update_sound_speed(p);
  }
  // Drift: PU's, with the diffusion rate in the prediction of u (exchange mode keeps it apart).
  static void drift(Part& p, double dt) {
    pu::drift(p, dt);
    if (p.du_dt_diffusion != 0) {
      pu::predict_u(p, p.du_dt_diffusion * dt);
      pu::update_sound_speed(p);
    }
  }
  // internal_energy and pressure are PU's (inherited).

  static std::vector<OutputField<Part>> output_fields() {
    return {
        {"VelocityDivergences", "Velocity divergence from the density loop", units::inverse_time, 1,
         [](const Part& p, double* out) { out[0] = p.div_v; }},
        {"BalsaraSwitch", "Balsara factor (without alpha)", units::none, 1,
         [](const Part& p, double* out) { out[0] = p.balsara; }},
        {"ViscosityParameters", "Artificial viscosity alpha of the particles", units::none, 1,
         [](const Part& p, double* out) { out[0] = p.alpha; }},
        {"DiffusionParameters", "Thermal diffusion alpha_D of the particles", units::none, 1,
         [](const Part& p, double* out) { out[0] = p.alpha_D; }},
        {"LaplacianInternalEnergies", "Laplacian of the internal energy from the gradient loop",
         UnitExponents{0, 0, -2}, 1, [](const Part& p, double* out) { out[0] = p.laplace_u; }},
        {"SignalVelocities", "Signal velocity from the gradient loop", units::velocity, 1,
         [](const Part& p, double* out) { out[0] = p.v_sig; }},
    };
  }
};

}  // namespace arena
