// Tests of ANARCHY-PU (hydro/anarchy_pu.hpp; docs/physics.md 2.4): the viscosity switch (rest, shear,
// blast front, decay on tau = H/(ell c)), the diffusion switch (uniform u, contact), the pair
// terms, and energy and momentum conservation in short in-process runs on small lattices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "hydro/anarchy_pu.hpp"
#include "sim_helpers.hpp"

using namespace arena;
using Kernel = kernels::WendlandC2;
using Sim = Simulation<AnarchyPu, Kernel>;
using Part = AnarchyPuPart;

namespace {

// Scheme parameters as a parameter file would give them (every key defaulted unless set).
AnarchyPu::Params params_from(const std::string& yaml = "") {
  auto file = ParameterFile::from_string("Scheme:\n  kernel: wendland-c2\n" + yaml);
  return AnarchyPu::read_params(file);
}

double H_of(const Part& p) { return Kernel::gamma * p.h; }

// Particles indexed by id - 1 (the engine reorders them along a Morton curve).
std::vector<const Part*> by_id(Sim& sim) {
  std::vector<const Part*> out(sim.particles().size());
  for (const auto& p : sim.particles()) out[p.id - 1] = &p;
  return out;
}

double max_of(Sim& sim, double Part::*field) {
  double m = -HUGE_VAL;
  for (const auto& p : sim.particles()) m = std::max(m, p.*field);
  return m;
}

// A small Sedov-like blast: n^3 cold lattice, the 8 particles around the centre share E = 1.
InitialConditions blast_ic(int n) {
  auto ic = test::lattice(n, 1.0, 1.5e-6);
  std::vector<std::size_t> order(ic.x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto r2 = [&](std::size_t i) { return norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return r2(a) < r2(b); });
  for (int k = 0; k < 8; ++k) ic.u[order[k]] = 1.0 / (8 * ic.m[order[k]]);
  return ic;
}

// The pair of the force-pair tests: a hot, denser particle a next to a cold one b, with their
// switches, and the pair's geometry from a's side (ab) and from b's (ba).
struct HotColdPair {
  Part a, b;
  Vec3 dx{0.1, 0.05, -0.02};
  ForcePair ab, ba;
};
HotColdPair hot_cold_pair() {
  HotColdPair pair;
  Part &a = pair.a, &b = pair.b;
  a.m = 1.0, b.m = 0.7;
  a.h = b.h = 0.2;
  a.rho = 1.2, b.rho = 0.9;
  a.u = a.u_full = 3.0, b.u = b.u_full = 1.0;
  a.P = (hydro_gamma - 1) * a.rho * a.u, b.P = (hydro_gamma - 1) * b.rho * b.u;
  pu::update_sound_speed(a);
  pu::update_sound_speed(b);
  a.alpha = 1.2, b.alpha = 0.4;
  a.balsara = 0.9, b.balsara = 0.6;
  a.alpha_D = 0.3, b.alpha_D = 0.5;
  a.v_sig = 4.0, b.v_sig = 3.0;
  const double r = norm(pair.dx);
  const auto Wa = kernels::evaluate<Kernel>(r, 1 / a.h), Wb = kernels::evaluate<Kernel>(r, 1 / b.h);
  pair.ab = ForcePair{pair.dx, r, 1 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w};
  pair.ba = ForcePair{-1.0 * pair.dx, r, 1 / r, Wb.dw_dr, Wa.dw_dr, Wb.w, Wa.w};
  return pair;
}

// The force loop's evaluation of the pair (i, j) from both sides. Neither particle has closed a
// step (diffusion_dt < 0): what the exchange form would leave for an inactive partner is
// dropped; these tests look at the rates.
void evaluate_pair(Part& i, Part& j, const ForcePair& ij, const ForcePair& ji, const AnarchyPu::Params& params) {
  double unused_share = 0;
  AnarchyPu::force_reset(i);
  AnarchyPu::force_reset(j);
  AnarchyPu::force_pair(i, j, ij, params, unused_share);
  AnarchyPu::force_pair(j, i, ji, params, unused_share);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Parameters and the per-particle pieces.

TEST(AnarchyPu, ParameterDefaultsAreSwiftValues) {
  const auto p = params_from();
  EXPECT_DOUBLE_EQ(p.pu.viscosity.alpha, 0.1);
  EXPECT_DOUBLE_EQ(p.alpha_max, 2.0);
  EXPECT_DOUBLE_EQ(p.alpha_min, 0.0);
  EXPECT_DOUBLE_EQ(p.viscosity_length, 0.25);
  EXPECT_DOUBLE_EQ(p.diffusion_alpha_initial, 0.0);
  EXPECT_DOUBLE_EQ(p.diffusion_beta, 0.01);
  EXPECT_DOUBLE_EQ(p.diffusion_alpha_max, 1.0);
  EXPECT_DOUBLE_EQ(p.diffusion_alpha_min, 0.0);
  EXPECT_FALSE(p.pu.u_change_timestep);  // as SWIFT@HEAD, unlike PU
  EXPECT_DOUBLE_EQ(p.kernel_gamma, Kernel::gamma);
  auto file = ParameterFile::from_string(
      "Scheme: {kernel: cubic-spline}\nSPH: {viscosity_alpha: 0.3, viscosity_alpha_max: 1.5, viscosity_length: 0.1,"
      " diffusion_beta: 0.02, u_change_timestep: true}\n");
  const auto q = AnarchyPu::read_params(file);
  EXPECT_DOUBLE_EQ(q.pu.viscosity.alpha, 0.3);
  EXPECT_DOUBLE_EQ(q.alpha_max, 1.5);
  EXPECT_DOUBLE_EQ(q.viscosity_length, 0.1);
  EXPECT_DOUBLE_EQ(q.diffusion_beta, 0.02);
  EXPECT_TRUE(q.pu.u_change_timestep);
  EXPECT_DOUBLE_EQ(q.kernel_gamma, kernels::CubicSpline::gamma);
  EXPECT_NO_THROW(file.check_unknown());
}

// Steps 1-6 of the switch update on one particle, against the formulas written out by hand.
TEST(AnarchyPu, SwitchUpdateFormulas) {
  const auto params = params_from();
  Part p;
  p.h = 0.1;
  p.c = 2.0;
  p.u = 4.0;
  p.v_sig = 5.0;
  const double H = Kernel::gamma * p.h;

  // First evaluation (dt = 0): alpha takes its initial value and nothing else moves.
  p.alpha = -1;
  p.div_v = -3.0;
  p.laplace_u = 7.0;
  AnarchyPu::prepare_force(p, params, 0.0);
  EXPECT_DOUBLE_EQ(p.alpha, 0.1);
  EXPECT_DOUBLE_EQ(p.alpha_D, 0.0);
  EXPECT_DOUBLE_EQ(p.div_v_prev, -3.0);

  // Compression growing (div v falling): alpha jumps to alpha_loc at once.
  const double dt = 1e-3;
  p.div_v = -13.0;  // (div v)-dot = -1e4
  p.laplace_u = 0;
  AnarchyPu::prepare_force(p, params, dt);
  const double S = H * H * 1e4;
  const double alpha_loc = 2.0 * S / (S + 0.25 * 25.0);
  EXPECT_NEAR(p.alpha, alpha_loc, 1e-14);
  EXPECT_GT(p.alpha, 1.0);
  EXPECT_DOUBLE_EQ(p.div_v_prev, -13.0);

  // Expanding afterwards (S = 0): exponential decay towards 0 on tau = H / (ell c).
  const double alpha_before = p.alpha;
  p.div_v = -5.0;
  AnarchyPu::prepare_force(p, params, dt);
  EXPECT_NEAR(p.alpha, alpha_before * std::exp(-0.25 * p.c * dt / H), 1e-14);

  // Diffusion: signed source beta_D H lap(u)/sqrt(u), then decay at v_sig / H, clipped.
  p.alpha_D = 0.2;
  p.laplace_u = 50.0;
  AnarchyPu::prepare_force(p, params, dt);
  const double rate = 0.01 * H * 50.0 / std::sqrt(4.0) - 0.2 * 5.0 / H;
  EXPECT_NEAR(p.alpha_D, 0.2 + rate * dt, 1e-14);
  p.laplace_u = -1e6;  // a hot particle among cold ones: clipped at alpha_D,min
  AnarchyPu::prepare_force(p, params, dt);
  EXPECT_EQ(p.alpha_D, 0.0);
  p.laplace_u = 1e12;  // clipped at alpha_D,max
  AnarchyPu::prepare_force(p, params, dt);
  EXPECT_EQ(p.alpha_D, 1.0);
  // alpha_min is a floor.
  const auto floored = params_from("SPH: {viscosity_alpha_min: 0.05}\n");
  p.alpha = 0.05;
  AnarchyPu::prepare_force(p, floored, 1.0);
  EXPECT_DOUBLE_EQ(p.alpha, 0.05);
}

// The diffusion term moves energy from hot to cold, conserves it pairwise, and the pair force
// conserves momentum.
TEST(AnarchyPu, ForcePairDiffusionAndSymmetry) {
  const auto params = params_from();
  auto setup = hot_cold_pair();
  Part &a = setup.a, &b = setup.b;
  const Vec3 dx = setup.dx;
  const ForcePair ab = setup.ab, ba = setup.ba;
  a.gradh_F = 0.01, b.gradh_F = -0.02;
  a.v = {0.3, 0, 0}, b.v = {-0.2, 0.1, 0};
  evaluate_pair(a, b, ab, ba, params);
  const Vec3 momentum = a.m * a.a_hydro + b.m * b.a_hydro;
  EXPECT_NEAR(norm(momentum), 0.0, 1e-12 * norm(a.a_hydro));
  const double energy_rate = a.m * (a.du_dt + dot(a.v, a.a_hydro)) + b.m * (b.du_dt + dot(b.v, b.a_hydro));
  EXPECT_NEAR(energy_rate, 0.0, 1e-12 * std::abs(a.m * a.du_dt));

  // Diffusion alone (no pressure, no viscosity): hot a cools, cold b heats, by equal energy
  // (the rate form, SPH.diffusion_conservative_exchange: false, puts it into du/dt).
  const auto rate_form = params_from("SPH: {diffusion_conservative_exchange: false}\n");
  Part c = a, d = b;
  c.alpha = d.alpha = 0;
  c.P = d.P = 0;
  evaluate_pair(c, d, ab, ba, rate_form);
  EXPECT_LT(c.du_dt, 0.0);
  EXPECT_GT(d.du_dt, 0.0);
  EXPECT_NEAR(c.m * c.du_dt + d.m * d.du_dt, 0.0, 1e-14 * std::abs(c.m * c.du_dt));
  const double mu = std::min(dot(c.v - d.v, dx), 0.0) / ab.r;
  const double expected =
      d.m * 0.4 * std::max(c.c + d.c + mu, 0.0) * (c.u - d.u) * (ab.dWi_dr + ab.dWj_dr) / (c.rho + d.rho);
  EXPECT_NEAR(c.du_dt, expected, 1e-12 * std::abs(expected));
}

// SPH.diffusion_speed: swift2019 (issue 21, item 6; docs/physics.md 2.4) puts v_ij . x_ij where
// the default puts mu_ij in the diffusion speed v_D, and changes nothing else: the same
// acceleration to the bit, a du/dt that differs by exactly the diffusion term's change, and the
// pair still exchanges equal and opposite energies.
TEST(AnarchyPu, DiffusionSpeedOptionChangesOnlyTheDiffusionSpeed) {
  const auto mu_form = params_from("SPH: {diffusion_conservative_exchange: false}\n");
  const auto old_form = params_from("SPH: {diffusion_conservative_exchange: false, diffusion_speed: swift2019}\n");
  ASSERT_FALSE(mu_form.diffusion_speed_2019);
  ASSERT_TRUE(old_form.diffusion_speed_2019);
  EXPECT_THROW(params_from("SPH: {diffusion_speed: fast}\n"), InputError);
  auto setup = hot_cold_pair();
  Part &a = setup.a, &b = setup.b;
  const Vec3 dx = setup.dx;
  const ForcePair ab = setup.ab, ba = setup.ba;
  const double r = ab.r;
  // Receding (mu = 0, v_ij . x_ij > 0) and approaching (mu < 0) pairs.
  for (const Vec3 v_ab : {Vec3{0.5, -0.1, 0}, Vec3{-2.0, -0.4, 0.3}}) {
    a.v = v_ab, b.v = {};
    auto pair_rates = [&](const AnarchyPu::Params& params, Part& i, Part& j) {
      i = a, j = b;
      evaluate_pair(i, j, ab, ba, params);
    };
    Part a1, b1, a2, b2;
    pair_rates(mu_form, a1, b1);
    pair_rates(old_form, a2, b2);
    EXPECT_EQ(a1.a_hydro.x, a2.a_hydro.x);
    EXPECT_EQ(b1.a_hydro.y, b2.a_hydro.y);
    const double dvdx = dot(a.v - b.v, dx), mu = std::min(dvdx, 0.0) / r;
    const double per_speed = b.m * 0.4 * (a.u - b.u) * (ab.dWi_dr + ab.dWj_dr) / (a.rho + b.rho);
    const double expected_change = per_speed * (std::max(a.c + b.c + dvdx, 0.0) - std::max(a.c + b.c + mu, 0.0));
    ASSERT_NE(expected_change, 0.0);
    EXPECT_NEAR(a2.du_dt - a1.du_dt, expected_change, 1e-12 * std::abs(expected_change));
    // Energy still balances: the viscous and pressure parts are unchanged, the diffusion is antisymmetric.
    const double energy_rate = a2.m * (a2.du_dt + dot(a2.v, a2.a_hydro)) + b2.m * (b2.du_dt + dot(b2.v, b2.a_hydro));
    EXPECT_NEAR(energy_rate, 0.0, 1e-12 * std::abs(a2.m * a2.du_dt));
  }
}

// SPH.viscosity_signal_speed: pair (docs/physics.md 2.4; stress/README.md, Noh) puts the pair's
// own c_i + c_j - 3 mu_ij where the default puts the mean of the two gradient-loop maxima: the
// same as the default with both maxima set to that pair speed, no viscosity for a receding pair
// either way, and the pair's energy still balances.
TEST(AnarchyPu, ViscositySignalSpeedOptionUsesThePairSpeed) {
  const auto maxima = params_from("SPH: {diffusion_conservative_exchange: false}\n");
  const auto pair = params_from("SPH: {diffusion_conservative_exchange: false, viscosity_signal_speed: pair}\n");
  ASSERT_FALSE(maxima.viscosity_pair_speed);
  ASSERT_TRUE(pair.viscosity_pair_speed);
  EXPECT_THROW(params_from("SPH: {viscosity_signal_speed: fastest}\n"), InputError);
  auto setup = hot_cold_pair();
  Part &a = setup.a, &b = setup.b;
  const Vec3 dx = setup.dx;
  const ForcePair ab = setup.ab, ba = setup.ba;
  const double r = ab.r;
  a.alpha_D = b.alpha_D = 0;
  a.v_sig = 14.0, b.v_sig = 12.0;  // neighbourhood maxima above this pair's own speed
  auto rates = [&](const AnarchyPu::Params& params, double v_sig_grad_a, double v_sig_grad_b, Part& i, Part& j) {
    i = a, j = b;
    i.v_sig = v_sig_grad_a, j.v_sig = v_sig_grad_b;
    evaluate_pair(i, j, ab, ba, params);
  };
  for (const Vec3 v_ab : {Vec3{-2.0, -0.4, 0.3}, Vec3{0.5, -0.1, 0}}) {  // approaching, receding
    a.v = v_ab, b.v = {};
    const double mu = std::min(dot(v_ab, dx), 0.0) / r, pair_speed = a.c + b.c - 3.0 * mu;
    Part a1, b1, a2, b2, a3, b3;
    rates(pair, a.v_sig, b.v_sig, a1, b1);
    rates(maxima, pair_speed, pair_speed, a2, b2);
    rates(maxima, a.v_sig, b.v_sig, a3, b3);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(a1.a_hydro[c], a2.a_hydro[c], 1e-14 * norm(a2.a_hydro));
      EXPECT_NEAR(b1.a_hydro[c], b2.a_hydro[c], 1e-14 * norm(b2.a_hydro));
    }
    EXPECT_NEAR(a1.du_dt, a2.du_dt, 1e-14 * std::abs(a2.du_dt));
    const double energy_rate = a1.m * (a1.du_dt + dot(a1.v, a1.a_hydro)) + b1.m * (b1.du_dt + dot(b1.v, b1.a_hydro));
    EXPECT_NEAR(energy_rate, 0.0, 1e-12 * std::abs(a1.m * a1.du_dt));
    if (mu < 0) {
      ASSERT_LT(pair_speed, 0.5 * (a.v_sig + b.v_sig));
      EXPECT_LT(a1.du_dt, a3.du_dt) << "less viscous heating with the smaller speed";
    } else {
      EXPECT_EQ(a1.a_hydro.x, a3.a_hydro.x) << "no viscosity for a receding pair";
      EXPECT_EQ(a1.du_dt, a3.du_dt);
    }
  }
}

// SPH.pressure_bar_drift (docs/physics.md 2.3): the default "u_ratio" drift scales P-bar by
// u_new / u_old on top of the density factor, diffusion's share of the predicted u included, so
// that u / P-bar and the sound speed follow the prediction; "density" scales it with rho only.
// PU's drift is the same function without the diffusion part.
TEST(AnarchyPu, PressureBarDriftFollowsThePredictedInternalEnergy) {
  const auto by_ratio = params_from(), by_density = params_from("SPH: {pressure_bar_drift: density}\n");
  ASSERT_TRUE(by_ratio.pu.pressure_follows_u);
  ASSERT_FALSE(by_density.pu.pressure_follows_u);
  EXPECT_THROW(params_from("SPH: {pressure_bar_drift: entropy}\n"), InputError);
  auto file = ParameterFile::from_string("SPH: {pressure_bar_drift: density}\n");
  EXPECT_FALSE(PressureEnergy::read_params(file).pressure_follows_u);
  Part start;
  start.m = 1e-3, start.h = 0.1, start.rho = 1.3, start.u = start.u_full = 2.0;
  start.P = 0.7;  // not (gamma-1) rho u: the neighbours' u weigh in P-bar, only the ratio is known
  start.dh_dt = 0.05, start.du_dt = -3.0;
  const double dt = 0.1;
  auto drifted = [&](const AnarchyPu::Params& params, double du_dt_diffusion) {
    Part p = start;
    AnarchyPu::prepare_force(p, params, 0.0);
    p.du_dt_diffusion = du_dt_diffusion;
    AnarchyPu::drift(p, dt);
    return p;
  };
  for (const double diffusion : {0.0, 1.2}) {
    const Part a = drifted(by_ratio, diffusion), b = drifted(by_density, diffusion);
    const double u_new = 2.0 + (-3.0 + diffusion) * dt;
    EXPECT_NEAR(a.u, u_new, 1e-15);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.rho, b.rho);
    EXPECT_NEAR(b.P, start.P * b.rho / start.rho, 1e-15) << "density only";
    EXPECT_NEAR(a.P, b.P * u_new / start.u, 1e-15) << "and by the ratio of u";
    EXPECT_NEAR(a.c, std::sqrt(hydro_gamma * a.P / a.rho), 1e-15);
    EXPECT_NEAR(b.c, std::sqrt(hydro_gamma * b.P / b.rho), 1e-15);
  }
}

// The energy drift that option removes (docs/anarchy_u_change.md): the Sedov IC of `ics sedov`
// at N = 16 (jittered lattice, the 15 particles nearest the centre share E = 1, P0 = 1e-6), where
// inactive cold particles next to the hot ones predict u forward for several of their neighbours'
// steps. Scaled with rho only, P-bar falls behind u. Measured with arena at N = 16: anarchy-pu
// -0.264 % against +0.068 %, PU without its u-change step -0.798 % against -0.222 %; N = 32:
// -0.840 % against +0.177 % and -0.578 % against -0.009 %. Here (another jitter): about -0.27 %
// against +0.15 % for anarchy-pu.
TEST(AnarchyPu, SedovEnergyDriftSmallerWhenPressureBarFollowsU) {
  auto ic = test::lattice(16, 1.0, 1.5e-6, 1e-3, 5);
  std::vector<std::size_t> order(ic.x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto r2 = [&](std::size_t i) { return norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return r2(a) < r2(b); });
  for (int k = 0; k < 15; ++k) ic.u[order[k]] = 1.0 / (15 * ic.m[order[k]]);
  auto drift_of = [&]<class S>(S, const std::string& yaml) {
    auto file = ParameterFile::from_string("Scheme:\n  kernel: wendland-c2\n" + yaml);
    Simulation<S, Kernel> sim(test::config_for("pbar-drift", 0.05), S::read_params(file), ic, {});
    double e0, e1;
    Vec3 p0, p1;
    test::totals<S>(sim.particles(), e0, p0);
    sim.initialise();
    std::uint64_t steps = 0;
    while (!sim.finished()) sim.step(), ++steps;
    test::totals<S>(sim.particles(), e1, p1);
    std::printf("%s '%s': %llu steps, dE/E %.4e\n", std::string(S::name).c_str(), yaml.c_str(),
                static_cast<unsigned long long>(steps), e1 / e0 - 1);
    return e1 / e0 - 1;
  };
  const std::string density = "SPH: {pressure_bar_drift: density}\n";
  const double anarchy_ratio = drift_of(AnarchyPu{}, ""), anarchy_density = drift_of(AnarchyPu{}, density);
  const std::string no_u_change = "SPH: {u_change_timestep: false}\n";
  const double pu_ratio = drift_of(PressureEnergy{}, no_u_change);
  const double pu_density =
      drift_of(PressureEnergy{}, "SPH: {u_change_timestep: false, pressure_bar_drift: density}\n");
  RecordProperty("anarchy_drift_u_ratio", std::to_string(anarchy_ratio));
  RecordProperty("anarchy_drift_density", std::to_string(anarchy_density));
  RecordProperty("pu_drift_u_ratio", std::to_string(pu_ratio));
  RecordProperty("pu_drift_density", std::to_string(pu_density));
  EXPECT_LT(std::abs(anarchy_ratio), 0.7 * std::abs(anarchy_density));
  EXPECT_LT(std::abs(pu_ratio), 0.5 * std::abs(pu_density));
}

// The conservative exchange (the default): each pair's diffusion is integrated over the common
// part of the two steps and applied once, antisymmetrically, at kick2, so that m_i du_i = -m_j du_j
// whatever the steps. Here a (step dt) is active twice while b (step 2 dt) is inactive once and
// then active with a; the rate form would give b its own rate times 2 dt instead.
TEST(AnarchyPu, DiffusionExchangeIsPairwiseConservativeAcrossTimeBins) {
  const auto params = params_from();
  ASSERT_TRUE(params.diffusion_exchange);
  Part a, b;
  a.m = 1.0, b.m = 0.7;
  a.h = b.h = 0.2;
  a.rho = 1.2, b.rho = 0.9;
  a.u = a.u_full = 3.0, b.u = b.u_full = 1.0;
  pu::update_sound_speed(a);
  a.c = 2.0, b.c = 1.0;
  a.alpha = b.alpha = 0;
  a.alpha_D = 0.3, b.alpha_D = 0.5;
  a.v_sig = b.v_sig = 3.0;
  const Vec3 dx{0.1, 0.05, -0.02};
  const double r = norm(dx);
  const auto Wa = kernels::evaluate<Kernel>(r, 1 / a.h), Wb = kernels::evaluate<Kernel>(r, 1 / b.h);
  const ForcePair ab{dx, r, 1 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w};
  const ForcePair ba{-1.0 * dx, r, 1 / r, Wb.dw_dr, Wa.dw_dr, Wb.w, Wa.w};
  const auto set_switches = [&](Part& p, double alpha_D, double dt) {
    p.diffusion_exchange_mode = true;
    p.diffusion_dt = dt;  // what prepare_force sets (it would also update the switches)
    p.alpha_D = alpha_D;
  };
  const double E0 = a.m * a.u_full + b.m * b.u_full;
  const double dt = 1e-3;  // small enough that no kick reaches the "lose at most half" floor
  // t = dt: a closes a step of dt; b is mid-step (inactive).
  set_switches(a, 0.3, dt);
  AnarchyPu::force_reset(a);
  double b_share = 0;  // b's entry in the force loop's InactiveShare array
  AnarchyPu::force_pair(a, b, ab, params, b_share);
  const double rate_1 = a.du_dt_diffusion;
  ASSERT_LT(rate_1, 0.0) << "hot a cools";
  AnarchyPu::receive_inactive(b, b_share);
  EXPECT_DOUBLE_EQ(b.diffusion_exchange, -rate_1 * dt * a.m / b.m) << "b's share, waiting for its kick2";
  EXPECT_EQ(b_share, 0.0) << "taken";
  AnarchyPu::kick(a, 0.5 * dt);  // kick2: applies the exchange once
  AnarchyPu::kick(a, 0.5 * dt);  // kick1 of the next step: nothing more
  EXPECT_DOUBLE_EQ(a.u_full, 3.0 + rate_1 * dt);
  EXPECT_EQ(a.diffusion_exchange, 0.0);
  a.u = a.u_full;
  // t = 2 dt: both close their steps (a: dt, b: 2 dt); each side integrates over dt.
  set_switches(a, 0.3, dt);
  set_switches(b, 0.5, 2 * dt);
  AnarchyPu::force_reset(a);
  AnarchyPu::force_reset(b);
  AnarchyPu::force_pair(a, b, ab, params, b_share);
  AnarchyPu::force_pair(b, a, ba, params, b_share);
  EXPECT_EQ(b_share, 0.0) << "both active: no share for an inactive partner";
  EXPECT_NEAR(a.m * a.du_dt_diffusion + b.m * b.du_dt_diffusion, 0.0, 1e-13 * std::abs(a.m * a.du_dt_diffusion));
  AnarchyPu::kick(a, 0.5 * dt);
  AnarchyPu::kick(b, dt);
  const double E1 = a.m * a.u_full + b.m * b.u_full;
  EXPECT_NEAR(E1, E0, 1e-14 * E0) << "the thermal energy is conserved pairwise";
  EXPECT_GT(b.u_full, 1.0);
  EXPECT_NEAR(b.u_full - 1.0, -(a.m / b.m) * dt * (rate_1 + a.du_dt_diffusion), 1e-13 * b.u_full);
}

// ---------------------------------------------------------------------------------------------
// Switch behaviour in runs.

// A uniform box at rest: alpha_loc = 0, so alpha decays from its initial value exactly as
// alpha_0 exp(-ell c t / H) (c and H constant), and alpha_D stays 0. Starting at alpha_min it
// stays there. The hot box (u = 25, c = 5.3, tau = H/(ell c) = 0.23) shows the decay over ~1 tau.
TEST(AnarchyPu, UniformBoxAtRestDecaysAndStaysAtAlphaMin) {
  for (const double alpha0 : {1.5, 0.0}) {
    const auto params = params_from("SPH: {viscosity_alpha: " + std::to_string(alpha0) + "}\n");
    Sim sim(test::config_for("anarchy-rest", 0.2), params, test::lattice(8, 1.0, 25.0), {});
    sim.initialise();
    while (!sim.finished()) sim.step();
    for (const auto& p : sim.particles()) {
      const double tau = H_of(p) / (0.25 * p.c);
      EXPECT_NEAR(p.alpha, alpha0 * std::exp(-sim.time() / tau), 1e-9) << "alpha0 = " << alpha0;
      EXPECT_LT(p.alpha_D, 1e-12);
      EXPECT_NEAR(p.balsara, 0.0, 1e-8);
    }
    if (alpha0 > 0) {
      EXPECT_LT(max_of(sim, &Part::alpha), 0.5 * alpha0);  // decayed by more than half
    } else {
      EXPECT_LT(max_of(sim, &Part::alpha), 1e-12);
    }
  }
}

// A pure shear flow v_x = v0 sin(2 pi y): div v vanishes, curl v does not. The Balsara factor
// switches the viscosity off (B ~ 1e-2) and alpha stays near alpha_min (lattice noise in div v
// as rows slide past each other lifts it by < 1 % of alpha_max), so alpha B is ~1e-5, where the
// fixed alpha = 0.8 of PU would give ~1e-2.
TEST(AnarchyPu, ShearFlowKeepsViscosityOff) {
  const auto params = params_from("SPH: {viscosity_alpha: 0.0}\n");
  auto ic = test::lattice(12, 1.0, 1.0);
  for (std::size_t i = 0; i < ic.x.size(); ++i) ic.v[i] = {0.5 * std::sin(2 * std::numbers::pi * ic.x[i].y), 0, 0};
  Sim sim(test::config_for("anarchy-shear", 0.1), params, ic, {});
  sim.initialise();
  double max_alpha = 0, max_balsara = 0, max_effective = 0;
  while (!sim.finished()) {
    sim.step();
    for (const auto& p : sim.particles()) {
      max_alpha = std::max(max_alpha, p.alpha);
      max_balsara = std::max(max_balsara, p.balsara);
      max_effective = std::max(max_effective, p.alpha * p.balsara);
    }
  }
  RecordProperty("max_alpha", std::to_string(max_alpha));
  RecordProperty("max_balsara", std::to_string(max_balsara));
  std::printf("shear: max alpha %.3e, max B %.3e, max alpha B %.3e\n", max_alpha, max_balsara, max_effective);
  EXPECT_LT(max_alpha, 0.02);
  EXPECT_LT(max_balsara, 0.02);
  EXPECT_LT(max_effective, 1e-4);
}

// A small blast on individual steps with the limiter: alpha rises above 1 at the shock front, and
// behind it, where div v no longer falls (S = 0), it decays by exactly exp(-ell c dt / H) per
// step of the particle's own length dt, so shocked gas ends far below its peak.
TEST(AnarchyPu, BlastFrontRaisesAlphaWhichDecaysBehind) {
  // The decay check below recomputes the switch's factor from the c a particle has after its step.
  // With SPH.pressure_bar_kick: self, kick2 moves P-bar and so c after the switch has used them
  // (by 1e-3 here), so the run keeps SWIFT's reset; the switch is the same code either way.
  const auto params = params_from("SPH: {pressure_bar_kick: keep}\n");
  auto config = test::config_for("anarchy-blast", 0.04);
  Sim sim(config, params, blast_ic(12), {});
  sim.initialise();
  const double time_base = config.time_end / static_cast<double>(max_ticks);
  const std::size_t n = sim.particles().size();
  std::vector<double> alpha_prev(n), div_prev(n), peak_alpha(n, 0.0);
  std::vector<IntegerTime> end_prev(n);
  std::vector<TimeBin> bin_prev(n);
  auto remember = [&] {
    for (const auto* p : by_id(sim)) {
      const std::size_t k = p->id - 1;
      alpha_prev[k] = p->alpha;
      div_prev[k] = p->div_v;
      bin_prev[k] = p->time_bin;
      end_prev[k] = end_of_step(*p);
    }
  };
  remember();
  double best_alpha = 0, best_radius = 0;
  std::size_t decay_checks = 0;
  double worst_decay_error = 0;
  while (!sim.finished()) {
    sim.step();
    IntegerTime now = 0;
    for (const auto& p : sim.particles()) now = std::max(now, p.ti_begin);
    if (sim.finished()) now = max_ticks;
    for (const auto* p : by_id(sim)) {
      const std::size_t k = p->id - 1;
      if (end_prev[k] != now) continue;  // not active in this step
      peak_alpha[k] = std::max(peak_alpha[k], p->alpha);
      if (p->alpha > best_alpha) {
        best_alpha = p->alpha;
        best_radius = norm(p->x - Vec3{0.5, 0.5, 0.5});
      }
      // div v rose over the step, so alpha_loc = 0 and alpha decays over the step now ending.
      if (p->div_v >= div_prev[k] && alpha_prev[k] > 0.05) {
        const double dt = static_cast<double>(bin_step(bin_prev[k])) * time_base;
        const double expected = alpha_prev[k] * std::exp(-0.25 * p->c * dt / H_of(*p));
        worst_decay_error = std::max(worst_decay_error, std::abs(p->alpha - expected) / expected);
        ++decay_checks;
      }
    }
    remember();
  }
  // The shock front: the pressure maximum. alpha there exceeds 1 (and never alpha_max).
  const Vec3 centre{0.5, 0.5, 0.5};
  const Part* peak_P = &sim.particles()[0];
  for (const auto& p : sim.particles())
    if (p.P > peak_P->P) peak_P = &p;
  const double r_front = norm(peak_P->x - centre);
  double front_alpha = 0, front_radial_v = 0;
  for (const auto& p : sim.particles()) {
    const double r = norm(p.x - centre);
    if (std::abs(r - r_front) < 0.05 && p.alpha > front_alpha) {
      front_alpha = p.alpha;
      front_radial_v = dot(p.v, p.x - centre) / r;
    }
  }
  RecordProperty("front_alpha", std::to_string(front_alpha));
  EXPECT_GT(r_front, 0.2);
  EXPECT_GT(front_alpha, 1.0);
  EXPECT_GT(front_radial_v, 0.0);
  EXPECT_LE(best_alpha, 2.0);
  EXPECT_GT(decay_checks, 100u);
  EXPECT_LT(worst_decay_error, 1e-12);
  // Gas behind the front (inside the pressure peak): alpha has fallen from its peak. (At this
  // resolution tau = H/(ell c) ~ 0.5 exceeds t_end, so the fall is modest; the exact per-step
  // factor is checked above and the long-time decay in the uniform box.)
  std::size_t behind = 0, decayed = 0;
  double worst_ratio = 0;
  for (const auto* p : by_id(sim)) {
    if (norm(p->x - centre) > r_front || peak_alpha[p->id - 1] < 0.5) continue;
    ++behind;
    const double ratio = p->alpha / peak_alpha[p->id - 1];
    worst_ratio = std::max(worst_ratio, ratio);
    if (ratio < 0.99) ++decayed;
  }
  std::printf(
      "blast: front r = %.3f alpha %.3f (max %.3f at r = %.3f), %zu decay checks (worst %.2e), "
      "%zu of %zu behind decayed, worst ratio %.3f\n",
      r_front, front_alpha, best_alpha, best_radius, decay_checks, worst_decay_error, decayed, behind, worst_ratio);
  EXPECT_GT(behind, 10u);
  EXPECT_GT(decayed, 0.9 * behind);
}

// ---------------------------------------------------------------------------------------------
// Diffusion switch in runs.

// Uniform u on a jittered lattice: lap(u) starts at 0 and u stays nearly uniform, so alpha_D ~ 0.
TEST(AnarchyPu, DiffusionOffForUniformInternalEnergy) {
  const auto params = params_from();
  Sim sim(test::config_for("anarchy-uniform-u", 0.1), params, test::lattice(10, 1.0, 1.0, 0.02), {});
  sim.initialise();
  double max_alpha_D = 0;
  while (!sim.finished()) {
    sim.step();
    max_alpha_D = std::max(max_alpha_D, max_of(sim, &Part::alpha_D));
  }
  RecordProperty("max_alpha_D", std::to_string(max_alpha_D));
  std::printf("uniform u: max alpha_D %.3e\n", max_alpha_D);
  EXPECT_LT(max_alpha_D, 1e-3);  // the contact test below reaches > 1e-2
}

// A contact discontinuity at equal pressure (u = 1 | u = 2, with m u equal so P-bar is flat):
// alpha_D switches on at the cold side of both interfaces, stays 0 far from them, and heat
// flows from hot to cold.
TEST(AnarchyPu, DiffusionOnAcrossContactDiscontinuity) {
  const auto params = params_from();
  constexpr int n = 16;
  auto ic = test::lattice(n, 1.0, 1.0);
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (ic.x[i].x > 0.5) ic.m[i] *= 0.5, ic.u[i] = 2.0;
  auto config = test::config_for("anarchy-contact", 0.1);
  config.global_timestep = true;
  Sim sim(config, params, ic, {});
  sim.initialise();
  double e0;
  Vec3 p0;
  test::totals<AnarchyPu>(sim.particles(), e0, p0);
  while (!sim.finished()) sim.step();
  double near_cold_min = HUGE_VAL, far_max = 0, near_cold_u_min = HUGE_VAL, near_hot_max = 0;
  for (const auto& p : sim.particles()) {
    const double d = std::min({std::abs(p.x.x - 0.5), p.x.x, 1.0 - p.x.x});  // to the nearest interface
    const bool cold = p.x.x < 0.5;
    const bool first_layer = d < 0.5 / n + 1e-3;
    if (cold && first_layer) {
      near_cold_min = std::min(near_cold_min, p.alpha_D);
      near_cold_u_min = std::min(near_cold_u_min, p.u);
    }
    if (!cold && first_layer) near_hot_max = std::max(near_hot_max, p.alpha_D);
    if (d > H_of(p) + 0.5 / n) far_max = std::max(far_max, p.alpha_D);
  }
  RecordProperty("near_cold_alpha_D", std::to_string(near_cold_min));
  RecordProperty("far_alpha_D", std::to_string(far_max));
  std::printf("contact: near cold alpha_D %.3e, far %.3e, near hot %.3e, cold u %.6f\n", near_cold_min, far_max,
              near_hot_max, near_cold_u_min);
  EXPECT_GT(near_cold_min, 1e-3);
  EXPECT_LT(far_max, 1e-2 * near_cold_min);
  EXPECT_LT(near_hot_max, 1e-12);          // lap(u) < 0 there: clipped at alpha_D,min
  EXPECT_GT(near_cold_u_min, 1.0 + 1e-4);  // heated by diffusion (PU keeps this contact exactly)
  double e1;
  Vec3 p1;
  test::totals<AnarchyPu>(sim.particles(), e1, p1);
  EXPECT_NEAR(e1, e0, 1e-4 * e0);
}

// ---------------------------------------------------------------------------------------------
// Conservation on global steps with every switch active: a jittered box with random velocities
// and two u states, plus a hot spot.

TEST(AnarchyPu, ConservesEnergyAndMomentum) {
  const auto params = params_from("SPH: {diffusion_alpha: 0.1}\n");
  auto ic = test::lattice(10, 1.0, 1.0, 0.1, 7);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.3);
  for (std::size_t i = 0; i < ic.x.size(); ++i) {
    ic.v[i] = {gauss(rng), gauss(rng), gauss(rng)};
    if (ic.x[i].x > 0.5) ic.u[i] = 2.0;
    if (norm2(ic.x[i] - Vec3{0.25, 0.25, 0.25}) < 0.01) ic.u[i] = 10.0;
  }
  auto config = test::config_for("anarchy-conservation", 0.05);
  config.global_timestep = true;
  Sim sim(config, params, ic, {});
  double e0, scale = 0;
  Vec3 p0;
  test::totals<AnarchyPu>(sim.particles(), e0, p0);
  for (const auto& p : sim.particles()) scale += p.m * norm(p.v);
  sim.initialise();
  while (!sim.finished()) sim.step();
  double e1;
  Vec3 p1;
  test::totals<AnarchyPu>(sim.particles(), e1, p1);
  RecordProperty("relative_energy_error", std::to_string((e1 - e0) / e0));
  std::printf("conservation: dE/E %.3e, |dP| %.3e of %.3e\n", (e1 - e0) / e0, norm(p1 - p0), scale);
  EXPECT_LT(std::abs(e1 - e0), 1e-4 * e0);
  EXPECT_LT(norm(p1 - p0), 1e-13 * scale);
  EXPECT_GT(max_of(sim, &Part::alpha_D), 0.0);
  EXPECT_GT(max_of(sim, &Part::alpha), 0.1);
}

// ---------------------------------------------------------------------------------------------
// P-bar at kick2 (SPH.pressure_bar_kick; docs/physics.md 2.4). Kick2 resets the predicted u to
// u_full; with "self" P-bar, dP-bar/dh and F_i follow through their self term, which is exactly
// what a density loop run with the particle's new u (and its neighbours' unchanged) gives.

TEST(AnarchyPu, PressureBarAtKick2EqualsTheDensitySumWithTheNewInternalEnergy) {
  ASSERT_TRUE(params_from().pressure_bar_self_kick);
  ASSERT_FALSE(params_from("SPH: {pressure_bar_kick: keep}\n").pressure_bar_self_kick);
  EXPECT_THROW(params_from("SPH: {pressure_bar_kick: ratio}\n"), InputError);
  const auto params = params_from();
  auto ic = test::lattice(8, 1.0, 1.0, 0.05, 11);
  for (std::size_t i = 0; i < ic.x.size(); ++i) ic.u[i] = ic.x[i].x < 0.5 ? 1e-6 : 2.0;  // a contact
  constexpr std::uint64_t id = 100;  // the particle whose u jumps: cold, 0.25 from the hot side at x < 0
  const std::size_t k = id - 1;
  ASSERT_LT(ic.u[k], 1.0);
  for (const double u_new : {3e-3, 0.5, 7e-7}) {  // x 3000 (a diffusion exchange), x 5e5, a loss
    auto ic_new = ic;
    ic_new.u[k] = u_new;
    Sim before(test::config_for("pbar-kick-a", 0.1), params, ic, {});
    Sim fresh(test::config_for("pbar-kick-b", 0.1), params, ic_new, {});
    before.initialise();
    fresh.initialise();
    Part p = *by_id(before)[k];
    const Part& q = *by_id(fresh)[k];
    ASSERT_EQ(p.h, q.h);  // h from the positions only
    ASSERT_EQ(p.u, ic.u[k]);
    p.u_full = u_new;
    Part kept = p;
    AnarchyPu::reset_predicted(p);
    kept.pressure_bar_follows_kick = false;
    AnarchyPu::reset_predicted(kept);
    EXPECT_EQ(p.u, u_new);
    EXPECT_NEAR(p.P, q.P, 1e-12 * q.P) << "u_new " << u_new;
    EXPECT_NEAR(p.gradh_F, q.gradh_F, 1e-12 * std::abs(q.gradh_F) + 1e-18);
    EXPECT_NEAR(p.c, q.c, 1e-12 * q.c);
    EXPECT_EQ(kept.P, by_id(before)[k]->P) << "keep: SWIFT's reset";
    std::printf("u %.1e -> %.1e: P-bar %.6e (fresh density loop %.6e, kept %.6e)\n", ic.u[k], u_new, p.P, q.P, kept.P);
  }
}

// The sedov-hard mechanism (stress/README.md) on a 16^3 jittered lattice with the cubic spline:
// E = 1000 in the 15 central particles, u = 1.5e-10 around them (a contrast of 1e13). A cold
// particle next to the front sits on a step four times the hot one's; at its kick2 it takes the
// whole step's diffusion exchange (up to x 6e5 in u) while its P-bar is the density loop's, made
// with its old u and cold neighbours. Then u_i / P-bar_i, the weight of its term in every
// neighbour's PU force, is up to 1.8e7 x too large and the neighbours are thrown out at 1e4 x the sound
// speed (measured: E_tot x 98 within three steps). With P-bar following its self term, P-bar_i >=
// (gamma-1) m_i W_ii u_i always, so u_i / P-bar_i <= 1 / ((gamma-1) m_i W_ii): the run conserves
// energy and every particle keeps the bound at every step.
TEST(AnarchyPu, HardSedovCubicStaysBoundedWhenPressureBarFollowsTheKick) {
  using Cubic = kernels::CubicSpline;
  auto ic = test::lattice(16, 1.0, 1.5e-10, 0.05, 5);
  std::vector<std::size_t> order(ic.x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto r2 = [&](std::size_t i) { return norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return r2(a) < r2(b); });
  for (int k = 0; k < 15; ++k) ic.u[order[k]] = 1000.0 / (15 * ic.m[order[k]]);
  struct Outcome {
    double energy_drift = 0, worst_weight = 0;  // worst u (gamma-1) m W_ii / P-bar over particles and steps
    bool failed = false;
  };
  auto run = [&](const std::string& kick) {
    auto file = ParameterFile::from_string("Scheme:\n  kernel: cubic-spline\nSPH: {pressure_bar_kick: " + kick + "}\n");
    auto config = test::config_for("pbar-kick-sedov-hard-" + kick, 4e-4);
    config.dt_min = 1e-9;  // the scene's
    Simulation<AnarchyPu, Cubic> sim(config, AnarchyPu::read_params(file), ic, {});
    Outcome out;
    double e0, e1;
    Vec3 p0, p1;
    test::totals<AnarchyPu>(sim.particles(), e0, p0);
    auto weigh = [&] {
      for (const auto& p : sim.particles())
        if (p.P > 0)
          out.worst_weight =
              std::max(out.worst_weight, p.u * (hydro_gamma - 1.0) * p.m * kernels::self_value<Cubic>(1.0 / p.h) / p.P);
    };
    auto energy = [&] {
      double e;
      Vec3 momentum;
      test::totals<AnarchyPu>(sim.particles(), e, momentum);
      return e;
    };
    try {
      sim.initialise();
      weigh();
      // A run whose energy has doubled has shown the blow-up: stop it there (it takes 200 steps more).
      while (!sim.finished() && energy() < 2 * e0) sim.step(), weigh();
    } catch (const NumericalError& e) {
      out.failed = true;
      std::printf("%s: %s\n", kick.c_str(), e.what());
    }
    test::totals<AnarchyPu>(sim.particles(), e1, p1);
    out.energy_drift = e1 / e0 - 1;
    std::printf("pressure_bar_kick %s: dE/E %.4e, worst u (g-1) m W_ii / P-bar %.3e%s\n", kick.c_str(),
                out.energy_drift, out.worst_weight, out.failed ? " (failed)" : "");
    return out;
  };
  const Outcome self = run("self"), keep = run("keep");
  RecordProperty("energy_drift_self", std::to_string(self.energy_drift));
  RecordProperty("energy_drift_keep", std::to_string(keep.energy_drift));
  EXPECT_FALSE(self.failed);
  EXPECT_LT(std::abs(self.energy_drift), 0.01);
  EXPECT_LE(self.worst_weight, 1.0 + 1e-9) << "P-bar_i >= (gamma-1) m_i W_ii u_i";
  // The mechanism: SWIFT's reset leaves u_i / P-bar_i orders of magnitude above the bound, and the
  // energy at least doubles (measured: x 150 by t = 4e-4 if left to run).
  EXPECT_GT(keep.worst_weight, 100.0);
  EXPECT_TRUE(keep.failed || keep.energy_drift > 1.0);
}
