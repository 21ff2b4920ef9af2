#pragma once
// Density-based SPH with the fixed Monaghan viscosity: DU (density-energy, SWIFT "minimal",
// docs/physics.md 2.1) and DA (density-entropy, SWIFT "gadget2", 2.2). The two differ only in the
// thermal variable, so one template serves both, with a policy type per variable.
#include <cmath>
#include <string_view>
#include <vector>

#include "hydro/force_pair_batch.hpp"
#include "hydro/sph_common.hpp"
#include "io/output_field.hpp"

namespace arena {

struct DensitySphPart : sph::SphPart {
  double f_gradh = 1;  // grad-h factor f_i (paper eq. 7)
  double thermal = 0;  // predicted u (DU) or A (DA)
  double thermal_full = 0;
  double dthermal_dt = 0;
};

// DU: the thermal variable is u; P = (gamma - 1) rho u.
struct EnergyVariable {
  static constexpr std::string_view scheme_name = "du";
  static constexpr std::string_view description = "Density-Energy SPH (SWIFT Minimal), fixed viscosity";
  static double pressure(double rho, double u) { return (hydro_gamma - 1.0) * rho * u; }
  static double internal_energy(double rho, double u) {
    (void)rho;
    return u;
  }
  static double from_internal_energy(double rho, double u) {
    (void)rho;
    return u;
  }
};

// DA: the thermal variable is A = P / rho^gamma; only viscosity changes it.
struct EntropyVariable {
  static constexpr std::string_view scheme_name = "da";
  static constexpr std::string_view description = "Density-Entropy SPH (SWIFT Gadget2), fixed viscosity";
  static double pressure(double rho, double A) { return A * std::pow(rho, hydro_gamma); }
  static double internal_energy(double rho, double A) {
    return A * std::pow(rho, hydro_gamma - 1.0) / (hydro_gamma - 1.0);
  }
  static double from_internal_energy(double rho, double u) {
    return (hydro_gamma - 1.0) * u / std::pow(rho, hydro_gamma - 1.0);
  }
};

template <class Variable>
struct DensitySph {
  using Part = DensitySphPart;
  static constexpr std::string_view name = Variable::scheme_name;
  static constexpr std::string_view description = Variable::description;
  static constexpr bool has_gradient_loop = false;
  static constexpr bool is_entropy = std::is_same_v<Variable, EntropyVariable>;

  struct Params {
    sph::ViscosityParams viscosity;
  };
  static Params read_params(ParameterFile& file) { return {sph::ViscosityParams::read(file, 0.8)}; }

  // The IC gives u; DA converts it to A after the first density estimate.
  static void init_from_ic(Part& p, double u) {
    p.thermal = p.thermal_full = u;
    p.dthermal_dt = 0;
  }
  static void after_first_density(Part& p) {
    if constexpr (is_entropy) {
      p.thermal_full = Variable::from_internal_energy(p.rho, p.thermal_full);
      p.thermal = p.thermal_full;
    }
  }

  // The density loop's sums (sph::DensitySums) with d rho/dh, which only f_gradh needs.
  struct DensitySums : sph::DensitySums {
    double drho_dh = 0;
  };
  static DensitySums density_begin(Part& p, double w0, double dw0_dh) {
    DensitySums s;
    sph::density_self_common(s, p, w0);
    s.drho_dh = p.m * dw0_dh;
    return s;
  }
  static void density_pair(DensitySums& s, const Part& pi, const Part& pj, const DensityPair& pair) {
    sph::density_pair_common(s, pi, pj, pair);
    s.drho_dh += pj.m * pair.Wi.dw_dh;
  }
  static void density_finish(Part& p, const DensitySums& s, const DensityContext& ctx) {
    sph::density_finish_common(p, s);
    // Paper eq. 7 with HEAD's guards translated to it (docs/physics.md 1.5).
    const double bracket = p.h / (3.0 * p.rho) * s.drho_dh;
    p.f_gradh = (ctx.at_h_max || bracket < -0.9999) ? 1.0 : 1.0 / (1.0 + bracket);
  }

  static void update_eos(Part& p) {
    p.P = Variable::pressure(p.rho, p.thermal);
    p.c = p.rho > 0 ? std::sqrt(hydro_gamma * p.P / p.rho) : 0.0;
  }
  static void prepare_force(Part& p, const Params& params, double /*dt_current*/) {
    update_eos(p);
    p.balsara = sph::balsara(p, params.viscosity.alpha);
  }

  static void force_reset(Part& p) {
    p.a_hydro = {};
    p.dthermal_dt = 0;
    p.dh_dt = 0;
    p.v_sig = p.c;
  }

  // What the force loop reads of a partner, packed into one cache line for every particle before
  // the loop (sim/force_loop.hpp): a partner's fields lie on four or five of its particle's lines.
  // P / rho^2 with the grad-h factor is then taken once per particle, not once per pair, by the
  // same operations (the same bits).
  struct alignas(64) ForceSource {
    Vec3 v;
    double m, rho, c, balsara, P_over_rho2;
  };
  static ForceSource force_source(const Part& p) {
    return {p.v, p.m, p.rho, p.c, p.balsara, p.f_gradh * p.P / (p.rho * p.rho)};
  }

  // One side of the symmetric force pair (docs/physics.md 2.0-2.2).
  static void force_pair(Part& pi, const Part& pj, const ForcePair& pair, const Params& params) {
    force_pair(pi, force_source(pj), pair, params);
  }
  static void force_pair(Part& pi, const ForceSource& pj, const ForcePair& pair, const Params&) {
    const Vec3 v_ij = pi.v - pj.v;
    const double P_over_rho2_i = pi.f_gradh * pi.P / (pi.rho * pi.rho);
    const double P_over_rho2_j = pj.P_over_rho2;
    const double gi = pair.dWi_dr * pair.r_inv;  // grad_i W_i = gi dx
    const double gj = pair.dWj_dr * pair.r_inv;  // grad_i W_j = gj dx
    const double g_mean = 0.5 * (gi + gj);
    const auto visc = sph::viscosity(pi, pj, v_ij, pair, pi.balsara + pj.balsara);
    const double dvdx = dot(v_ij, pair.dx);

    const double acc = -pj.m * (P_over_rho2_i * gi + P_over_rho2_j * gj + visc.nu * g_mean);
    pi.a_hydro += acc * pair.dx;
    const double visc_heating = 0.5 * pj.m * visc.nu * dvdx * g_mean;
    if constexpr (is_entropy) {
      pi.dthermal_dt += visc_heating;  // scaled to dA/dt in end_force
    } else {
      pi.dthermal_dt += pj.m * P_over_rho2_i * dvdx * gi + visc_heating;
    }
    pi.dh_dt -= pj.m / pj.rho * dvdx * gi;
    pi.v_sig = std::max(pi.v_sig, visc.v_sig);
  }

  // The pairs of one chunk of partners (sim/force_loop.hpp): each pair's terms side by side in
  // SIMD lanes (the two divisions and the gathers of the partners' sources among them), then
  // added into i one partner at a time in the chunk's order. The terms are force_pair's
  // expressions with the multiply-adds that GCC fuses in force_pair (-ffp-contract=fast) written
  // out as madd (force_pair_batch.hpp), and the sums are force_pair's (fused where it fuses them): the same bits
  // (tests/test_force_chunk.cpp). Left to the compiler, the loops would fuse other products: a
  // vectorised loop takes a different operand of a + b * c + d * e, and a vectorised in-order sum
  // rounds each product before adding it.
  static void force_chunk(Part& pi, const ForceSource* sources, const ForcePairBatch& b, const Params&) {
    constexpr int capacity = ForcePairBatch::capacity;
    alignas(64) double acc[capacity], heat[capacity], heat_factor[capacity], dh_factor[capacity], gi_of[capacity];
    const double P_over_rho2_i = pi.f_gradh * pi.P / (pi.rho * pi.rho);
    const Vec3 vi = pi.v;
    const double ci = pi.c, rhoi = pi.rho, Bi = pi.balsara;
    double v_sig = pi.v_sig;
#pragma omp simd reduction(max : v_sig)
    for (int k = 0; k < b.n; ++k) {
      const ForceSource& pj = sources[b.j[k]];
      const double vx = vi.x - pj.v.x, vy = vi.y - pj.v.y, vz = vi.z - pj.v.z;
      const double gi = b.dWi[k] * b.r_inv[k];
      const double gj = b.dWj[k] * b.r_inv[k];
      const double g_mean = 0.5 * (gi + gj);
      const double dvdx = madd(vz, b.dz[k], madd(vx, b.dx[k], vy * b.dy[k]));
      // sph::viscosity
      const double mu = std::min(dvdx, 0.0) * b.r_inv[k];
      const double pair_v_sig = madd(-sph::viscosity_beta, mu, ci + pj.c);
      const double nu = -0.5 * (Bi + pj.balsara) * mu * pair_v_sig / (rhoi + pj.rho);
      acc[k] = -pj.m * madd(nu, g_mean, madd(P_over_rho2_i, gi, pj.P_over_rho2 * gj));
      const double visc_heating_factor = 0.5 * pj.m * nu * dvdx;  // times g_mean: the heating
      if constexpr (is_entropy)
        heat_factor[k] = visc_heating_factor, heat[k] = g_mean;
      else
        heat[k] = madd(visc_heating_factor, g_mean, pj.m * P_over_rho2_i * dvdx * gi);
      dh_factor[k] = pj.m / pj.rho * dvdx;
      gi_of[k] = gi;
      v_sig = std::max(v_sig, pair_v_sig);  // a maximum: the same in any order
    }
    Vec3 a = pi.a_hydro;
    double dthermal = pi.dthermal_dt, dh = pi.dh_dt;
    for (int k = 0; k < b.n; ++k) {
      a.x = madd(acc[k], b.dx[k], a.x);
      a.y = madd(acc[k], b.dy[k], a.y);
      a.z = madd(acc[k], b.dz[k], a.z);
      if constexpr (is_entropy)
        dthermal = madd(heat_factor[k], heat[k], dthermal);
      else
        dthermal += heat[k];
      dh = madd(-dh_factor[k], gi_of[k], dh);
    }
    pi.a_hydro = a, pi.dthermal_dt = dthermal, pi.dh_dt = dh, pi.v_sig = v_sig;
  }

  static void end_force(Part& p) {
    p.dh_dt *= p.h / 3.0;
    if constexpr (is_entropy) p.dthermal_dt *= (hydro_gamma - 1.0) / std::pow(p.rho, hydro_gamma - 1.0);
  }

  static double timestep(const Part& p, const Params&, double cfl, double kernel_gamma) {
    return sph::cfl_timestep(p, cfl, kernel_gamma);
  }

  static void kick(Part& p, double dt) {
    p.v_full += (p.a_hydro + p.a_grav) * dt;
    sph::kick_thermal(p.thermal_full, p.dthermal_dt, dt);
  }
  static void reset_predicted(Part& p) {
    p.v = p.v_full;
    p.thermal = p.thermal_full;
    update_eos(p);
  }
  static void drift(Part& p, double dt) {
    p.v += (p.a_hydro + p.a_grav) * dt;
    sph::drift_h_and_density(p, dt);
    p.thermal = std::max(p.thermal + p.dthermal_dt * dt, 0.0);
    update_eos(p);
  }

  static double internal_energy(const Part& p) { return Variable::internal_energy(p.rho, p.thermal); }
  static double pressure(const Part& p) { return p.P; }

  static std::vector<OutputField<Part>> output_fields() {
    std::vector<OutputField<Part>> fields = {
        {"VelocityDivergences", "Velocity divergence from the density loop", units::inverse_time, 1,
         [](const Part& p, double* out) { out[0] = p.div_v; }},
        {"BalsaraSwitch", "Balsara factor times the viscosity alpha", units::none, 1,
         [](const Part& p, double* out) { out[0] = p.balsara; }},
    };
    if constexpr (is_entropy)
      fields.push_back({"Entropies", "Entropic function A = P / rho^gamma", units::entropy, 1,
                        [](const Part& p, double* out) { out[0] = p.thermal; }});
    return fields;
  }
};

using DensityEnergy = DensitySph<EnergyVariable>;
using DensityEntropy = DensitySph<EntropyVariable>;

}  // namespace arena
