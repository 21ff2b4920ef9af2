#pragma once
// GizmoScheme<Policy>: the scheme interface (hydro/scheme_concept.hpp) shared by GIZMO-MFM and
// GIZMO-MFV (docs/physics.md 2.5-2.7, 3.2-3.4). Policy (gizmo_mfm.hpp, gizmo_mfv.hpp) supplies the name,
// the Riemann flux and whether mass flows.
//
// Time integration (normative, SWIFT@2019): the force loop leaves flux RATES dQ/dt; each half-kick
// adds rate x dt to Q; the drift predicts the primitives from the rates. Option
// Gizmo.conservative_flux_exchange (SWIFT@HEAD): the force loop integrates the fluxes over
// min(dt_i, dt_j) and gives inactive neighbours their share, kick2 applies them once, and the
// drift predicts the primitives from their gradients.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>
#include <vector>

#include "hydro/gizmo/gizmo_common.hpp"
#include "hydro/gizmo/gizmo_flux.hpp"
#include "hydro/gizmo/gizmo_flux_batch.hpp"
#include "hydro/scheme_concept.hpp"
#include "io/output_field.hpp"

namespace arena::gizmo {

// exp(x) with SWIFT's 4th-order series for |x| < 0.2 (approx_expf).
inline double exp_factor(double x) {
  if (std::abs(x) < 0.2) return 1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x / 24.0)));
  return std::exp(x);
}

template <class Policy>
struct GizmoScheme {
  using Part = GizmoPart;
  using Params = gizmo::Params;
  static constexpr std::string_view name = Policy::name;
  static constexpr std::string_view description = Policy::description;
  static constexpr bool has_gradient_loop = true;
  static constexpr bool has_mass_flux = Policy::mass_flux;

  static Params read_params(ParameterFile& file) { return gizmo::read_params(file); }

  // Q from the ICs: p = m v, E = m u.
  static void init_from_ic(Part& p, double u) {
    p.momentum = p.m * p.v;
    p.energy = p.m * u;
    p.w = p.v;
    p.w_corr = 1;
    p.flux_dt = -1;
  }
  static void after_first_density(Part&) {}

  // ---- density loop and the w_corr hooks of Simulation::density_stage ----------------------
  static void density_reset(Part& p) { gizmo::density_reset(p); }
  static void density_self(Part& p, double w0, double) { gizmo::density_self(p, w0); }
  static void density_pair(Part& pi, const Part&, const DensityPair& pair) { gizmo::density_pair(pi, pair); }
  // The pair sums in locals (DensityLoop::accumulate_density; density_pair above is the same sum).
  using DensitySums = gizmo::DensitySums;
  static DensitySums density_sums_begin(const Part& p) { return gizmo::density_sums_begin(p); }
  static void density_pair(DensitySums& s, const DensityPair& pair) { gizmo::density_pair(s, pair); }
  static void density_sums_end(Part& p, const DensitySums& s) { gizmo::density_sums_end(p, s); }
  static void density_finish(Part& p, const DensityContext&) { gizmo::density_finish(p); }
  static double smoothing_length_correction(const Part& p) { return p.w_corr; }
  static bool reduce_w_corr(Part& p) { return gizmo::reduce_w_corr(p); }

  // ---- gradient loop -------------------------------------------------------------------------
  using GradientSums = gizmo::GradientSums;
  using GradientSource = gizmo::GradientSource;
  static GradientSource gradient_source(const Part& p) { return gizmo::gradient_source(p); }
  static GradientSums gradient_begin(Part& p) { return gizmo::gradient_begin(p); }
  static void gradient_pair(GradientSums& s, const Part& pi, const GradientSource& pj, const DensityPair& pair) {
    gizmo::gradient_pair(s, pi, pj, pair);
  }
  // (with the cell limiter)
  static void gradient_finish(Part& p, const GradientSums& s, const Params& params) {
    gizmo::gradient_finish(p, s, params);
  }

  // ---- force (flux) loop ---------------------------------------------------------------------
  // The rates are zeroed (the cell limiter ran at the end of the gradient loop). dt_current is
  // the step being closed (0 at the initial evaluation).
  static void prepare_force(Part& p, const Params& params, double dt_current) {
    p.energy_conversion = params.energy_conversion;
    if (params.energy_conversion == EnergyConversion::predicted) p.u_predicted = predicted_velocity(p, dt_current);
    p.dm_dt = 0;
    p.dp_dt = {};
    p.dE_dt = 0;
    p.mass_flux_dx = {};
    p.dh_dt = 0;
    p.exchange_mode = params.conservative_flux_exchange;
    p.energy_floor = params.thermal_energy_floor;
    p.gravity_drift_2019 = Policy::mass_flux && params.gravity_drift_2019;
    if (p.exchange_mode) p.flux_dt = dt_current;
  }
  static void force_reset(Part&) {}
  static void force_pair(Part& pi, const Part& pj, const ForcePair& pair, const Params& params) {
    flux_pair<Policy>(pi, pj, pair, params);
  }
  // The flux is antisymmetric: the engine evaluates a pair of two active particles once and
  // collects j's share (Simulation::symmetric_force_stage).
  using PairShare = FluxShareOf<Policy>;
  static void force_pair_both(Part& pi, const Part& pj, const ForcePair& pair, const Params& params,
                              PairShare& share_j) {
    flux_pair<Policy>(pi, pj, pair, params, &share_j);
  }
  // The same for a chunk of partners at once (SIMD lanes), read in place from the particles (no
  // ForceSource: the force loop packs none); `shares` are indexed by particle.
  static void force_batch(Part& pi, const Part* parts, const NoSource*, const ForcePairBatch& batch,
                          const Params& params, PairShare* shares) {
    flux_batch<Policy>(pi, parts, batch, params, shares);
  }
  static void receive_pair(Part& p, PairShare& share) { receive_flux<Policy>(p, share); }
  // The conservative exchange also leaves inactive partners their share (the force loop's
  // blocks, taken in block order: the same bits at any thread count up to 8).
  static bool shares_to_inactive(const Params& params) { return params.conservative_flux_exchange; }
  static void receive_inactive(Part& p, PairShare& share) { receive_exchange<Policy>(p, share); }
  // a_hydro stays zero: the flux rates live in dp_dt, and the gravity time step (docs/physics.md 4,
  // sqrt(2 eta eps / |a_grav + a_hydro|)) must see gravity alone for GIZMO, as in SWIFT, whose
  // GIZMO parts carry no hydro acceleration into gravity_compute_timestep_self. Counting dp/dt / m
  // there only shortened GIZMO's steps in self-gravitating runs (Evrard); the hydro condition
  // already bounds them through v_max.
  //
  // The flux loop converted every pair's total-energy flux with the same u (conversion_velocity),
  // so dE/dt = dE_tot/dt - u.dp/dt + |u|^2 (dm/dt) / 2 can be taken back to the total-energy rate
  // (Gizmo.energy_conversion: total) or converted again with the predicted velocity (predicted),
  // without touching the loop. The conservative exchange keeps the loop's conversion.
  static void end_force(Part& p) {
    p.dh_dt *= p.h / 3.0;
    if (p.exchange_mode || p.energy_conversion == EnergyConversion::swift2019) return;
    const Vec3& u = conversion_velocity(p);
    if (p.energy_conversion == EnergyConversion::total) {
      p.dEtot_dt = p.dE_dt + dot(u, p.dp_dt) - 0.5 * norm2(u) * p.dm_dt;
    } else {
      const Vec3 du = u - p.u_predicted;
      p.dE_dt += dot(du, p.dp_dt) - 0.5 * dot(du, u + p.u_predicted) * p.dm_dt;
    }
  }

  // Delta t = C_CFL R / v_max with R = (3V/4pi)^(1/3), v_max = max(|w - v| + c, neighbour max).
  static double timestep(const Part& p, const Params&, double cfl, double) {
    const double v_max = std::max(norm(p.w - p.v_full) + p.c, p.v_sig);
    const double R = std::cbrt(3.0 * p.volume / (4.0 * std::numbers::pi));
    return v_max > 0 ? cfl * R / v_max : HUGE_VAL;
  }

  // Half-kick (docs/physics.md 2.5 "Kick"): gravity with the mass before the flux update, then the
  // fluxes, the energy floor and the rescue; v_full = p/m; w_corr = 1.
  // MFV's gravity work of the mass fluxes, -1/2 dt (sum_j F_m,ij x_ij) . a_grav, is part of the
  // energy change the floor bounds, as in Hopkins' GIZMO (kicks.c: dEnt_Gravity is in du_tot
  // before "lose at most half"). Outside the floor it drained the cold free surface of the
  // collapsing sphere: a constant -2.6e-9 per step on E = 3e-8 took E below 0 at t = 0.088, and
  // the rescue made 24 particles vacuum (stress/README.md).
  static void kick(Part& p, double dt) {
    const Vec3 gravity_midpoint = p.momentum + (0.5 * p.m * dt) * p.a_grav;
    p.momentum += (p.m * dt) * p.a_grav;
    double dE_gravity = 0;
    if constexpr (Policy::mass_flux) dE_gravity = -(0.5 * dt * dot(p.mass_flux_dx, p.a_grav));
    if (!p.exchange_mode) {
      const double dE =
          p.energy_conversion == EnergyConversion::total ? total_energy_kick(p, gravity_midpoint, dt) : p.dE_dt * dt;
      p.m += p.dm_dt * dt;
      p.momentum += p.dp_dt * dt;
      p.energy = floored_energy(p, p.energy + dE_gravity + dE);
      finish_kick(p);
    } else if (p.flux_dt >= 0) {  // kick2 closing a step: apply the exchanged fluxes once
      p.m += p.exchange_m;
      p.momentum += Vec3{p.exchange_p[0], p.exchange_p[1], p.exchange_p[2]};
      p.energy = floored_energy(p, p.energy + dE_gravity + p.exchange_E);
      p.exchange_m = p.exchange_E = 0;
      p.exchange_p = {};
      p.flux_dt = -1;
      finish_kick(p);
      primitives_from_conserved(p);  // the gradient drift starts from the updated state
    } else {
      p.energy = floored_energy(p, p.energy + dE_gravity);
      finish_kick(p);
    }
  }
  static void reset_predicted(Part& p) { p.v = p.v_full; }
  // Damped relaxation (glass making) acts on the evolved momentum, which sets v_full at each kick.
  static void damp(Part& p, double factor) {
    p.momentum *= factor;
    p.v_full *= factor;
  }

  // The drift over dt (docs/physics.md 2.5 "Drift"). P is predicted from E over the last step's
  // interval alone (SWIFT@2019), dt_last: this drift's end less the tick of the drift before it
  // that every particle made or would have made (the previous step's or a snapshot's; the
  // Stepper keeps it). Drifting every step, dt_last = dt; a lazy drift over several steps
  // (docs/physics.md 3.7) passes the same dt_last as the last of the drifts it stands for, and
  // its other terms add up over dt (x, rho, w, v), so it gives the eager drift's state up to
  // rounding and the h factor's second order (as SPH's).
  static void drift(Part& p, double dt) { drift(p, dt, dt); }
  static void drift(Part& p, double dt, double dt_last) {
    const double factor = exp_factor(p.dh_dt * dt / p.h);
    if (factor > 0 && factor < 2) p.h *= factor;  // rho is not rescaled geometrically
    if (!p.exchange_mode) {
      if constexpr (Policy::mass_flux)
        if (p.volume > 0) p.rho += p.dm_dt * dt / p.volume;
      if (p.m > 0) {
        p.w += p.dp_dt * (dt / p.m);
        p.P = (hydro_gamma - 1.0) * p.rho * floored_energy(p, p.energy + p.dE_dt * dt_last) / p.m;
      }
    } else {
      drift_with_gradients(p, dt);
    }
    p.v += dt * p.a_grav;  // the particle velocity feels gravity only
    if (p.gravity_drift_2019)
      p.w += p.v - p.v_full;  // SWIFT@2019 MFV: all of the gravity since the kick, at every drift
    else
      p.w += dt * p.a_grav;  // once per drift interval (docs/physics.md 2.5, "Drift")
    rescue(p.rho, p.w, p.P);
    update_sound_speed(p);
  }

  // Whether a drift over several steps at once is the drifts of each step in turn (the lazy
  // drift, docs/physics.md 3.7). Not with the options whose drift depends on the path: the
  // gradient drift of the conservative exchange (Euler steps with rates from the drifted state)
  // and SWIFT@2019's MFV gravity drift (w += v - v_full at every drift).
  static bool drift_is_additive(const Params& params) {
    return !params.conservative_flux_exchange && !(Policy::mass_flux && params.gravity_drift_2019);
  }

  static double internal_energy(const Part& p) { return p.m > 0 ? p.energy / p.m : 0.0; }
  // The state the rescue leaves (docs/physics.md 2.5: zero m or E makes the particle vacuum): legal,
  // so the health checks count it instead of failing on its zero mass and density.
  static bool is_vacuum(const Part& p) { return p.m == 0 && p.energy == 0; }
  static double pressure(const Part& p) { return p.P; }

  static std::vector<OutputField<Part>> output_fields() {
    return {
        {"Volumes",
         "Particle volumes V = 1 / sum_j W(r_ij, h_i)",
         {0, 3, 0},
         1,
         [](const Part& p, double* o) { o[0] = p.volume; }},
        {"FluidVelocities", "Primitive (fluid) velocities w", units::velocity, 3,
         [](const Part& p, double* o) { o[0] = p.w.x, o[1] = p.w.y, o[2] = p.w.z; }},
        {"ThermalEnergies",
         "Conserved thermal energies E = m u",
         {1, 2, -2},
         1,
         [](const Part& p, double* o) { o[0] = p.energy; }},
        {"DensityGradients",
         "Limited density gradients",
         {1, -4, 0},
         3,
         [](const Part& p, double* o) { o[0] = p.gradient[0].x, o[1] = p.gradient[0].y, o[2] = p.gradient[0].z; }},
        {"PressureGradients",
         "Limited pressure gradients",
         {1, -2, -2},
         3,
         [](const Part& p, double* o) { o[0] = p.gradient[4].x, o[1] = p.gradient[4].y, o[2] = p.gradient[4].z; }},
        {"ConditionNumbers", "Condition number of the E matrix", units::none, 1,
         [](const Part& p, double* o) { o[0] = std::isfinite(p.condition) ? p.condition : -1.0; }},
        {"GradientCorrections", "w_corr of the last density loop (SPH fallback below 0.5)", units::none, 1,
         [](const Part& p, double* o) { o[0] = p.w_corr; }},
        {"MaxSignalVelocities", "Largest pair signal speed of the last flux loop", units::velocity, 1,
         [](const Part& p, double* o) { o[0] = p.v_sig; }},
    };
  }

 private:
  // E after an update to `updated`: at least half the current E with the floor on, and never below
  // the smallest normal double once positive. Halving alone reaches 0 by underflow: the cold
  // collapse's surface particles, whose MFV gravity work exceeds E at every kick, went from
  // E = 3e-8 to 0 in about 1000 halvings (t = 0.42), and zero E made them vacuum (their mass and
  // momentum deleted; stress/README.md). GIZMO's kick, whose floor this is, has no such rescue:
  // the particle stays (almost) pressureless gas with its mass and momentum.
  static double floored_energy(const Part& p, double updated) {
    if (!p.energy_floor) return updated;
    const double floored = std::max(updated, 0.5 * p.energy);
    return p.energy > 0 ? std::max(floored, std::numeric_limits<double>::min()) : floored;
  }
  // The velocity the flux loop converts with: the particle velocity (MFM) or the fluid velocity
  // (MFV), both p/m as the last kick left them (MFM's v plus the gravity drift).
  static const Vec3& conversion_velocity(const Part& p) { return Policy::mass_flux ? p.w : p.v; }

  // Gizmo.energy_conversion: predicted. The velocity at the force evaluation closing a step of
  // length dt, predicted from the state kick1 left with the rates it applied, v + dt/2 dv/dt with
  // v = p/m and dv/dt = (dp/dt - v dm/dt)/m + a_grav: the midpoint of the half-kicks that will
  // apply the new rates (exact for MFM with a global step and rates constant over it). Hopkins'
  // GIZMO converts with this predicted velocity (VelPred).
  static Vec3 predicted_velocity(const Part& p, double dt) {
    if (!(p.m > 0)) return {};
    const Vec3 v = p.momentum * (1.0 / p.m);
    return v + (0.5 * dt) * ((p.dp_dt - p.dm_dt * v) * (1.0 / p.m) + p.a_grav);
  }

  // Gizmo.energy_conversion: total. A kick's thermal change is its total-energy flux F_E dt less
  // the kinetic-energy change its own fluxes make, so that the fluxes change E + |p|^2/2m by
  // exactly F_E dt (Hopkins 2015 sec. 2: the conserved energy is the total one). The kinetic
  // change is taken about q, the momentum halfway through the kick's gravity (the rest is
  // gravity's work, balanced by the potential): with dp = dp/dt dt and m0 -> m1 = m0 + dm/dt dt,
  // |q + dp|^2/2m1 - |q|^2/2m0 = (2 q.dp + |dp|^2)/2m1 - |q|^2 (dm/dt dt)/(2 m0 m1), written so
  // that a small dp on a large bulk velocity does not cancel. A kick with -dt undoes it exactly
  // (the limiter's wake-up). A particle the kick empties, or whose kinetic change is not finite,
  // keeps the rate form.
  static double total_energy_kick(const Part& p, const Vec3& q, double dt) {
    const double m0 = p.m, dm = p.dm_dt * dt, m1 = p.m + dm;
    if (!(m0 > 0) || !(m1 > 0)) return p.dE_dt * dt;
    const Vec3 dp = p.dp_dt * dt;
    double kinetic = 0;  // terms skipped when zero: q may be huge where gravity overflows
    if (dp.x != 0 || dp.y != 0 || dp.z != 0) kinetic += (2.0 * dot(q, dp) + norm2(dp)) / (2.0 * m1);
    if (dm != 0) kinetic -= norm2(q) * dm / (2.0 * m0 * m1);
    return std::isfinite(kinetic) ? p.dEtot_dt * dt - kinetic : p.dE_dt * dt;
  }

  static void finish_kick(Part& p) {
    if (p.energy < 0) p.energy = 0;  // E >= m u_min, u_min = 0
    rescue(p.m, p.momentum, p.energy);
    p.v_full = p.m > 0 ? p.momentum * (1.0 / p.m) : Vec3{};
    p.v = p.v_full;
    p.w_corr = 1;
  }

  // HEAD option: the primitives are predicted from their gradients (Euler equations in primitive
  // form, advection relative to the particle velocity), not from the flux rates.
  static void drift_with_gradients(Part& p, double dt) {
    if (!(p.rho > 0)) return;
    const auto& g = p.gradient;
    const double div_w = g[1].x + g[2].y + g[3].z;
    const Vec3 dv = p.w - p.v;
    const double rho = p.rho, P = p.P;
    p.rho -= dt * (rho * div_w + dot(dv, g[0]));
    p.w -= dt * (Vec3{dot(dv, g[1]), dot(dv, g[2]), dot(dv, g[3])} + g[4] * (1.0 / rho));
    p.P -= dt * (hydro_gamma * P * div_w + dot(dv, g[4]));
  }
};

}  // namespace arena::gizmo
