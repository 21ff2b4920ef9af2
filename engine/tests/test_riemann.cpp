// Tests of the GIZMO Riemann solvers (hydro/gizmo/riemann_*.hpp; docs/physics.md §2.5-2.7, §5.5).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "hydro/gizmo/riemann_common.hpp"
#include "hydro/gizmo/riemann_exact.hpp"
#include "hydro/gizmo/riemann_hllc.hpp"
#include "hydro/gizmo/riemann_vacuum.hpp"

using namespace arena;
using namespace arena::gizmo;

namespace {

constexpr double kGamma14 = 1.4;
constexpr double kGamma53 = 5.0 / 3.0;
const Vec3 kX{1, 0, 0};

// ---------------------------------------------------------------------------------------------
// Toro's five standard tests (Toro, Riemann Solvers and Numerical Methods, tables 4.1 and 4.3;
// gamma = 1.4): initial states and exact star states.
struct ToroTest {
  State1D L, R;
  double p_star, u_star, rho_starL, rho_starR;
};
const std::array<ToroTest, 5> kToro = {{
    {{1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 0.30313, 0.92745, 0.42632, 0.26557},
    {{1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, 0.00189, 0.0, 0.02185, 0.02185},
    {{1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 460.894, 19.5975, 0.57506, 5.99924},
    {{1.0, 0.0, 0.01}, {1.0, 0.0, 100.0}, 46.0950, -6.19633, 5.99242, 0.57511},
    {{5.99924, 19.5975, 460.894}, {5.99242, -6.19633, 46.0950}, 1691.64, 8.68975, 14.2823, 31.0426},
}};

RiemannState to3d(const State1D& s, const Vec3& n = kX, const Vec3& tangential = {}) {
  return {s.rho, s.u * n + tangential, s.P};
}

double flux_component(const Flux& f, int k) {
  switch (k) {
    case 0:
      return f.mass;
    case 1:
      return f.momentum.x;
    case 2:
      return f.momentum.y;
    case 3:
      return f.momentum.z;
    default:
      return f.energy;
  }
}

// |a - b| <= tol * (scale + |b|) for every component.
void expect_flux_near(const Flux& a, const Flux& b, double tol, double scale = 1.0, const char* what = "") {
  for (int k = 0; k < 5; ++k) {
    const double x = flux_component(a, k), y = flux_component(b, k);
    EXPECT_NEAR(x, y, tol * (scale + std::abs(y))) << what << " component " << k;
  }
}

bool flux_finite(const Flux& f) {
  for (int k = 0; k < 5; ++k)
    if (!std::isfinite(flux_component(f, k))) return false;
  return true;
}

// Random states, unit vectors and velocities (fixed seed: deterministic).
struct Rng {
  std::mt19937_64 gen{20190505};
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  double log_uniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  Vec3 vec(double s) { return {uniform(-s, s), uniform(-s, s), uniform(-s, s)}; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = vec(1.0);
      const double r = norm(v);
      if (r > 0.1 && r < 1.0) return v * (1.0 / r);
    }
  }
  RiemannState state(double vel = 1.0) { return {log_uniform(1e-2, 1e2), vec(vel), log_uniform(1e-2, 1e2)}; }
};

// The solvers take face-frame states; the engine boosts lab-frame states by -v_f. This helper
// does that, so tests can be written with lab-frame velocities.
enum class Solver { mfm, mfv_toro, mfv_2019, exact };
Flux lab_flux(Solver s, RiemannState L, RiemannState R, const Vec3& n, const Vec3& v_f, double gamma) {
  L.v -= v_f;
  R.v -= v_f;
  switch (s) {
    case Solver::mfm:
      return riemann_flux_mfm(L, R, n, v_f, gamma);
    case Solver::mfv_toro:
      return riemann_flux_mfv(L, R, n, v_f, gamma, HllcVariant::toro);
    case Solver::mfv_2019:
      return riemann_flux_mfv(L, R, n, v_f, gamma, HllcVariant::swift2019);
    default:
      return exact_godunov_flux(L, R, n, v_f, gamma);
  }
}
constexpr std::array<Solver, 4> kAllSolvers = {Solver::mfm, Solver::mfv_toro, Solver::mfv_2019, Solver::exact};

// Analytic Euler flux of a uniform lab-frame state through a face moving with v_f:
// F = F_euler(U).n - (v_f.n) U.
Flux analytic_moving_face_flux(const RiemannState& W, const Vec3& n, const Vec3& v_f, double gamma) {
  const double rel = dot(W.v - v_f, n);
  const double E = W.P / (gamma - 1.0) + 0.5 * W.rho * norm2(W.v);
  return {W.rho * rel, W.rho * rel * W.v + W.P * n, E * rel + W.P * dot(W.v, n)};
}

// ---------------------------------------------------------------------------------------------
// A tiny pair-exchange helper, as the flux loop does it (PHYSICS §2.5 step 7, with the total
// energy): the flux F (from i to j, times area and dt) leaves i and enters j.
struct Conserved {
  double m = 0;
  Vec3 p{};
  double E = 0;  // total energy
};
void exchange(Conserved& qi, Conserved& qj, const Flux& F, double area_dt) {
  qi.m -= area_dt * F.mass;
  qi.p -= area_dt * F.momentum;
  qi.E -= area_dt * F.energy;
  qj.m += area_dt * F.mass;
  qj.p += area_dt * F.momentum;
  qj.E += area_dt * F.energy;
}

}  // namespace

// =============================================================================================
// Exact solver
// =============================================================================================

TEST(RiemannExact, ToroStarStates) {
  for (std::size_t t = 0; t < kToro.size(); ++t) {
    const ToroTest& T = kToro[t];
    const ExactRiemannSolver rs(T.L, T.R, kGamma14);
    ASSERT_FALSE(rs.vacuum()) << "test " << t + 1;
    // Toro prints 5-6 significant digits, and test 5's inputs are themselves rounded.
    auto tol = [](double ref) { return 1e-5 * std::abs(ref) + 1e-5; };
    EXPECT_NEAR(rs.p_star(), T.p_star, tol(T.p_star)) << "test " << t + 1;
    EXPECT_NEAR(rs.u_star(), T.u_star, tol(T.u_star)) << "test " << t + 1;
    EXPECT_NEAR(rs.rho_star_left(), T.rho_starL, tol(T.rho_starL)) << "test " << t + 1;
    EXPECT_NEAR(rs.rho_star_right(), T.rho_starR, tol(T.rho_starR)) << "test " << t + 1;
    EXPECT_LE(rs.iterations(), 10) << "test " << t + 1;
    // The star pressure is a root of f_L + f_R + du to the requested tolerance: sample both
    // sides of the contact (pressure continuous, density jumps).
    const Sample1D a = rs.sample(rs.u_star() - 1e-9), b = rs.sample(rs.u_star() + 1e-9);
    EXPECT_EQ(a.side, -1);
    EXPECT_EQ(b.side, +1);
    EXPECT_DOUBLE_EQ(a.P, rs.p_star());
    EXPECT_DOUBLE_EQ(b.P, rs.p_star());
    EXPECT_DOUBLE_EQ(a.rho, rs.rho_star_left());
    EXPECT_DOUBLE_EQ(b.rho, rs.rho_star_right());
  }
}

TEST(RiemannExact, SodGamma53MatchesPhysicsTable) {
  // PHYSICS §5.5: left (1, 0, 1), right (1/8, 0, 0.1), gamma = 5/3.
  const ExactRiemannSolver rs({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, kGamma53);
  EXPECT_NEAR(rs.p_star(), 0.293945, 1e-6);
  EXPECT_NEAR(rs.u_star(), 0.841195, 1e-6);
  EXPECT_NEAR(rs.rho_star_left(), 0.479689, 1e-6);
  EXPECT_NEAR(rs.rho_star_right(), 0.229806, 1e-6);
  EXPECT_NEAR(rs.shock_speed_right(), 1.844473, 1e-6);
  EXPECT_NEAR(rs.sound_speed_left(), 1.290994, 1e-6);
  // Feature positions at t = 0.2 from x0 = 1.
  const double t = 0.2, x0 = 1.0;
  const double a_starL = rs.sound_speed_left() * std::pow(rs.p_star(), 0.2);  // (g-1)/(2g) = 1/5
  EXPECT_NEAR(x0 - rs.sound_speed_left() * t, 0.741801, 1e-6);
  EXPECT_NEAR(x0 + (rs.u_star() - a_starL) * t, 0.966120, 1e-6);
  EXPECT_NEAR(x0 + rs.u_star() * t, 1.168239, 1e-6);
  EXPECT_NEAR(x0 + rs.shock_speed_right() * t, 1.368895, 1e-6);
}

TEST(RiemannExact, SamplingRegionsAndFanContinuity) {
  const ToroTest& T = kToro[0];  // left rarefaction, contact, right shock
  const ExactRiemannSolver rs(T.L, T.R, kGamma14);
  const double aL = rs.sound_speed_left();
  const double head = T.L.u - aL;
  const double a_starL = aL * std::pow(rs.p_star() / T.L.P, 0.2 / 1.4);
  const double tail = rs.u_star() - a_starL;
  const double shock = rs.shock_speed_right();
  const double eps = 1e-10;
  auto near = [](const Sample1D& s, double rho, double u, double P, double tol) {
    EXPECT_NEAR(s.rho, rho, tol);
    EXPECT_NEAR(s.u, u, tol);
    EXPECT_NEAR(s.P, P, tol);
  };
  near(rs.sample(-10.0), T.L.rho, T.L.u, T.L.P, 0.0);
  near(rs.sample(10.0), T.R.rho, T.R.u, T.R.P, 0.0);
  // Fan continuous at its head and tail.
  near(rs.sample(head + eps), T.L.rho, T.L.u, T.L.P, 1e-8);
  near(rs.sample(tail - eps), rs.rho_star_left(), rs.u_star(), rs.p_star(), 1e-8);
  // Isentropic and a Riemann invariant constant inside the fan.
  for (double xi = head + 0.05; xi < tail; xi += 0.1) {
    const Sample1D s = rs.sample(xi);
    EXPECT_NEAR(s.P / std::pow(s.rho, 1.4), T.L.P / std::pow(T.L.rho, 1.4), 1e-12);
    const double a = std::sqrt(1.4 * s.P / s.rho);
    EXPECT_NEAR(s.u + 2.0 * a / 0.4, T.L.u + 2.0 * aL / 0.4, 1e-12);
    EXPECT_NEAR(s.u - a, xi, 1e-12);  // the characteristic through the origin
  }
  // Shock: Rankine-Hugoniot mass conservation across S.
  const Sample1D behind = rs.sample(shock - eps), ahead = rs.sample(shock + eps);
  EXPECT_NEAR(behind.rho * (behind.u - shock), ahead.rho * (ahead.u - shock), 1e-12);
  EXPECT_NEAR(behind.rho * (behind.u - shock) * behind.u + behind.P, ahead.rho * (ahead.u - shock) * ahead.u + ahead.P,
              1e-12);
}

TEST(RiemannExact, VacuumCases) {
  const double g = kGamma14;
  const State1D gas{1.0, 0.0, 1.0};
  const double a = std::sqrt(g);
  // Right vacuum: the front moves at u + 2a/(g-1); at xi = 0 the fan state (Toro 4.56).
  {
    const ExactRiemannSolver rs(gas, {0.0, 0.0, 0.0}, g);
    EXPECT_TRUE(rs.vacuum());
    EXPECT_NEAR(rs.u_star(), 2.0 * a / (g - 1.0), 1e-14);
    const Sample1D s = rs.sample(0.0);
    const double base = 2.0 / (g + 1.0);
    EXPECT_NEAR(s.rho, std::pow(base, 2.0 / (g - 1.0)), 1e-14);
    EXPECT_NEAR(s.u, base * a, 1e-14);
    EXPECT_NEAR(s.P, std::pow(base, 2.0 * g / (g - 1.0)), 1e-14);
    EXPECT_EQ(rs.sample(rs.u_star() + 1e-9).side, 0);
    EXPECT_EQ(rs.sample(-a - 1e-9).rho, 1.0);
  }
  // Left vacuum: mirror image.
  {
    const ExactRiemannSolver rs({0.0, 0.0, 0.0}, gas, g);
    EXPECT_TRUE(rs.vacuum());
    const Sample1D s = rs.sample(0.0);
    const double base = 2.0 / (g + 1.0);
    EXPECT_NEAR(s.rho, std::pow(base, 2.0 / (g - 1.0)), 1e-14);
    EXPECT_NEAR(s.u, -base * a, 1e-14);
    EXPECT_EQ(s.side, +1);
  }
  // Generated vacuum: |u| > 2a/(g-1) on both sides moving apart.
  {
    const double u = 2.0 * a / (g - 1.0) + 0.5;
    const ExactRiemannSolver rs({1.0, -u, 1.0}, {1.0, u, 1.0}, g);
    EXPECT_TRUE(rs.vacuum());
    EXPECT_EQ(rs.p_star(), 0.0);
    EXPECT_EQ(rs.sample(0.0).side, 0);
    EXPECT_EQ(rs.sample(-u - a - 1e-9).side, -1);
    EXPECT_EQ(rs.sample(u + a + 1e-9).side, +1);
  }
  // Just below the vacuum threshold: a tiny but positive p*, continuous with the vacuum limit.
  // Two rarefactions: p* = P (1 - (g-1) u/(2a))^(2g/(g-1)) = 1e-21 here.
  {
    const double u = 2.0 * a / (g - 1.0) * (1.0 - 1e-3);
    const ExactRiemannSolver rs({1.0, -u, 1.0}, {1.0, u, 1.0}, g);
    EXPECT_FALSE(rs.vacuum());
    EXPECT_NEAR(rs.p_star(), 1e-21, 1e-30);
    EXPECT_NEAR(rs.u_star(), 0.0, 1e-12);
    // Started from a poor guess (a shifted, asymmetric version), Newton still finds it.
    const ExactRiemannSolver rs2({1.0, -u, 1.0}, {1.0, u, 1.0 + 1e-12}, g);
    EXPECT_NEAR(rs2.p_star(), 1e-21, 1e-29);
  }
}

TEST(RiemannExact, NewtonConvergesOnRandomStates) {
  // States over many decades of density and pressure ratio, including near-vacuum ones: p* solves
  // f_L + f_R + du = 0 (residual at round-off relative to the velocity scale) in few iterations.
  Rng rng;
  int worst_iter = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double g = trial % 2 ? kGamma14 : kGamma53;
    const State1D L{rng.log_uniform(1e-6, 1e6), rng.uniform(-20, 20), rng.log_uniform(1e-6, 1e6)};
    const State1D R{rng.log_uniform(1e-6, 1e6), rng.uniform(-20, 20), rng.log_uniform(1e-6, 1e6)};
    const ExactRiemannSolver rs(L, R, g);
    const double aL = std::sqrt(g * L.P / L.rho), aR = std::sqrt(g * R.P / R.rho);
    ASSERT_EQ(rs.vacuum(), 2.0 * (aL + aR) / (g - 1.0) <= R.u - L.u);
    if (rs.vacuum()) continue;
    EXPECT_GT(rs.p_star(), 0.0);
    EXPECT_LE(std::abs(rs.residual()), 1e-11 * (std::abs(L.u) + std::abs(R.u) + aL + aR)) << "trial " << trial;
    worst_iter = std::max(worst_iter, rs.iterations());
  }
  EXPECT_LE(worst_iter, 30);
}

// =============================================================================================
// HLLC (MFV) against the exact Godunov flux
// =============================================================================================

// Measured relative differences |F_hllc - F_exact| / max(|F_exact|, |F_L|, |F_R|) per component
// (mass, normal momentum, energy), Toro variant, gamma = 1.4; asserted bounds are these rounded up:
//   test 1 (sonic rarefaction at the face):  0.0183  0.146  0.0309
//   test 2 (123 problem, near vacuum):       0       0.250  0        (mass, energy 0 by symmetry)
//   test 3 (strong left blast):              0.0011  0.104  0.0328
//   test 4 (strong right blast):             0.0011  0.104  0.0329
//   test 5 (colliding shocks, supersonic):   0       0      0        (both solvers take F_L)
// The momentum (pressure) flux is the least accurate: HLLC's star pressure comes from the PVRS
// wave-speed estimates, which miss the sonic point of test 1 and the near-vacuum of test 2.
TEST(RiemannHllc, GodunovFluxOnToroTests) {
  const std::array<std::array<double, 3>, 5> bound = {{
      {0.02, 0.15, 0.035},
      {1e-14, 0.26, 1e-14},
      {0.0015, 0.11, 0.035},
      {0.0015, 0.11, 0.035},
      {1e-14, 1e-14, 1e-14},
  }};
  for (std::size_t t = 0; t < kToro.size(); ++t) {
    const ToroTest& T = kToro[t];
    const RiemannState L = to3d(T.L), R = to3d(T.R);
    const Flux ex = exact_godunov_flux(L, R, kX, {}, kGamma14);
    const Flux hl = riemann_flux_mfv(L, R, kX, {}, kGamma14);
    const Flux fL = euler_flux(L, kX, kGamma14), fR = euler_flux(R, kX, kGamma14);
    const int comp[3] = {0, 1, 4};
    for (int c = 0; c < 3; ++c) {
      const int k = comp[c];
      const double scale =
          std::max({std::abs(flux_component(ex, k)), std::abs(flux_component(fL, k)), std::abs(flux_component(fR, k))});
      const double diff = std::abs(flux_component(hl, k) - flux_component(ex, k)) / scale;
      EXPECT_LE(diff, bound[t][c]) << "test " << t + 1 << " component " << k;
    }
    // No transverse momentum flux in a 1D problem.
    EXPECT_EQ(hl.momentum.y, 0.0);
    EXPECT_EQ(hl.momentum.z, 0.0);
  }
}

TEST(RiemannHllc, ConvergesToGodunovForWeakJumps) {
  // For jumps of relative size eps the HLLC and exact fluxes agree to O(eps^2).
  Rng rng;
  for (double eps : {1e-2, 1e-3}) {
    double worst = 0;
    for (int trial = 0; trial < 50; ++trial) {
      const RiemannState base = rng.state(1.0);
      auto perturb = [&](RiemannState s) {
        s.rho *= 1.0 + eps * rng.uniform(-1, 1);
        s.P *= 1.0 + eps * rng.uniform(-1, 1);
        s.v += eps * std::sqrt(base.P / base.rho) * rng.vec(1.0);
        return s;
      };
      const RiemannState L = perturb(base), R = perturb(base);
      const Vec3 n = rng.unit();
      const Flux ex = exact_godunov_flux(L, R, n, {}, kGamma53);
      const Flux hl = riemann_flux_mfv(L, R, n, {}, kGamma53);
      const double c = std::sqrt(kGamma53 * base.P / base.rho) + norm(base.v);
      const double scale[5] = {base.rho * c, base.rho * c * c, base.rho * c * c, base.rho * c * c,
                               base.rho * c * c * c};
      for (int k = 0; k < 5; ++k)
        worst = std::max(worst, std::abs(flux_component(hl, k) - flux_component(ex, k)) / scale[k]);
    }
    EXPECT_LT(worst, 0.5 * eps * eps) << "eps = " << eps;
  }
}

TEST(RiemannHllc, IsolatedContactIsExact) {
  // Same normal velocity and pressure, different density and tangential velocity: HLLC (and the
  // MFM estimate) resolve it exactly; the result equals the exact Godunov flux.
  const Vec3 n = Vec3{1, 2, 2} * (1.0 / 3.0);
  const Vec3 v_f{0.3, -0.2, 0.1};
  for (double un : {0.7, -0.4}) {
    const RiemannState L{1.0, un * n + Vec3{2, -1, 0}, 0.8};  // {2,-1,0} is orthogonal to n
    const RiemannState R{0.2, un * n + Vec3{0, 1, -1}, 0.8};
    for (Solver s : {Solver::mfv_toro, Solver::mfv_2019}) {
      expect_flux_near(
          riemann_flux_mfv(L, R, n, v_f, kGamma53, s == Solver::mfv_toro ? HllcVariant::toro : HllcVariant::swift2019),
          exact_godunov_flux(L, R, n, v_f, kGamma53), 1e-14, 1.0, "contact");
    }
    const WaveEstimates w = wave_estimates(L, R, n, kGamma53);
    EXPECT_NEAR(w.pstar, 0.8, 1e-15);
    EXPECT_NEAR(w.Sstar, un, 1e-15);
  }
}

// =============================================================================================
// Consistency, invariances, conservation
// =============================================================================================

TEST(RiemannFlux, IdenticalStatesGiveAnalyticEulerFlux) {
  Rng rng;
  for (int trial = 0; trial < 200; ++trial) {
    const double g = trial % 2 ? kGamma14 : kGamma53;
    const RiemannState W = rng.state(2.0);  // lab frame
    const Vec3 n = rng.unit();
    const Vec3 v_f = rng.vec(2.0);
    const Flux ref = analytic_moving_face_flux(W, n, v_f, g);
    const double scale = W.rho * std::pow(norm(W.v) + norm(v_f) + std::sqrt(g * W.P / W.rho), 3);
    for (Solver s : {Solver::mfv_toro, Solver::mfv_2019, Solver::exact})
      expect_flux_near(lab_flux(s, W, W, n, v_f, g), ref, 1e-13, scale, "uniform");
    // MFM: the face moves with the contact, i.e. with the fluid: (0, P n, P w.n).
    const Flux mfm = lab_flux(Solver::mfm, W, W, n, v_f, g);
    const Flux mfm_ref{0.0, W.P * n, W.P * dot(W.v, n)};
    expect_flux_near(mfm, mfm_ref, 1e-13, scale, "uniform MFM");
    EXPECT_EQ(mfm.mass, 0.0);
  }
}

TEST(RiemannFlux, GalileanConsistency) {
  // Boosting both lab states and the face velocity by b leaves the face-frame problem unchanged;
  // the lab flux must transform as F_m' = F_m, F_p' = F_p + b F_m, F_E' = F_E + b.F_p + b^2 F_m/2.
  Rng rng;
  for (int trial = 0; trial < 200; ++trial) {
    const RiemannState L = rng.state(1.0), R = rng.state(1.0);
    const Vec3 n = rng.unit(), v_f = rng.vec(1.0), b = rng.vec(3.0);
    RiemannState Lb = L, Rb = R;
    Lb.v += b;
    Rb.v += b;
    for (Solver s : kAllSolvers) {
      const Flux F = lab_flux(s, L, R, n, v_f, kGamma53);
      const Flux Fb = lab_flux(s, Lb, Rb, n, v_f + b, kGamma53);
      const Flux expect{F.mass, F.momentum + b * F.mass, F.energy + dot(b, F.momentum) + 0.5 * norm2(b) * F.mass};
      expect_flux_near(Fb, expect, 1e-12, 1e3, "boost");
    }
  }
  // The de-boost order (energy first, then momentum) is what makes this a group action.
  const Flux f{0.7, {0.1, -0.3, 0.2}, 1.3};
  const Vec3 v1{0.5, 0.2, -0.1}, v2{-0.3, 0.4, 0.9};
  expect_flux_near(deboost(deboost(f, v1), v2), deboost(f, v1 + v2), 1e-15, 1.0, "group");
}

TEST(RiemannFlux, MirrorSymmetry) {
  // Swapping L and R and flipping n flips the flux: F(R, L, -n) = -F(L, R, n).
  Rng rng;
  for (int trial = 0; trial < 500; ++trial) {
    RiemannState L = rng.state(2.0), R = rng.state(2.0);
    if (trial % 10 == 0) L = {0.0, {}, 0.0};  // vacuum sides
    if (trial % 10 == 5) R = {0.0, {}, 0.0};
    const Vec3 n = rng.unit(), v_f = rng.vec(1.0);
    for (Solver s : kAllSolvers) {
      const Flux F = lab_flux(s, L, R, n, v_f, kGamma53);
      const Flux Fm = lab_flux(s, R, L, -n, v_f, kGamma53);
      expect_flux_near(Fm, -F, 1e-12, 1e2, "mirror");
    }
  }
}

TEST(RiemannFlux, RotationInvariance) {
  // Rotating the states and the normal rotates the flux (here: the 1D Toro tests along a tilted
  // normal with transverse velocities).
  const Vec3 n = Vec3{2, -1, 2} * (1.0 / 3.0);
  const Vec3 t1 = Vec3{1, 2, 0} * (1.0 / std::sqrt(5.0));  // orthogonal to n
  for (const ToroTest& T : kToro) {
    const RiemannState L1 = to3d(T.L), R1 = to3d(T.R);
    const RiemannState L = to3d(T.L, n, 0.3 * t1), R = to3d(T.R, n, -0.7 * t1);
    for (Solver s : kAllSolvers) {
      const Flux F1 = lab_flux(s, L1, R1, kX, {}, kGamma14);
      const Flux F = lab_flux(s, L, R, n, {}, kGamma14);
      const double scale = std::abs(F1.energy) + std::abs(F1.momentum.x) + 1.0;
      EXPECT_NEAR(F.mass, F1.mass, 1e-12 * scale);
      EXPECT_NEAR(dot(F.momentum, n), F1.momentum.x, 1e-12 * scale);
      // Transverse momentum is advected with the upwind side's tangential velocity.
      const double vt = F.mass >= 0 ? 0.3 : -0.7;
      if (s != Solver::mfm) {
        EXPECT_NEAR(dot(F.momentum, t1), F.mass * vt, 1e-12 * scale);
      } else {
        EXPECT_NEAR(dot(F.momentum, t1), 0.0, 1e-12 * scale);
      }
    }
  }
}

TEST(RiemannFlux, PairExchangeConservesStructurally) {
  // Every conserved quantity leaving i enters j exactly, whatever the flux; and handling the pair
  // from j's side (j left, normal -n) produces the same update to round-off.
  Rng rng;
  for (int trial = 0; trial < 200; ++trial) {
    const RiemannState Wi = rng.state(1.0), Wj = rng.state(1.0);
    const Vec3 n = rng.unit(), v_f = rng.vec(0.5);
    const double area_dt = rng.log_uniform(1e-4, 1e-1);
    for (Solver s : kAllSolvers) {
      Conserved qi{1.0, {0.1, 0.2, 0.3}, 2.0}, qj{0.5, {-0.1, 0.0, 0.4}, 3.0};
      const Conserved qi0 = qi, qj0 = qj;
      const Flux F = lab_flux(s, Wi, Wj, n, v_f, kGamma53);
      exchange(qi, qj, F, area_dt);
      // Exact up to the rounding of the two additions.
      const double eps = 4e-16 * (10.0 + area_dt * (std::abs(F.mass) + norm(F.momentum) + std::abs(F.energy)));
      EXPECT_NEAR(qi.m + qj.m, qi0.m + qj0.m, eps);
      EXPECT_NEAR(norm(qi.p + qj.p - qi0.p - qj0.p), 0.0, eps);
      EXPECT_NEAR(qi.E + qj.E, qi0.E + qj0.E, eps);
      if (s == Solver::mfm) {
        EXPECT_EQ(qi.m, qi0.m);  // MFM: no mass crosses the face
      }
      // From j's side.
      Conserved ri = qi0, rj = qj0;
      exchange(rj, ri, lab_flux(s, Wj, Wi, -n, v_f, kGamma53), area_dt);
      EXPECT_NEAR(ri.m, qi.m, 1e-12);
      EXPECT_NEAR(ri.E, qi.E, 1e-11);
      EXPECT_NEAR(norm(ri.p - qi.p), 0.0, 1e-11);
    }
  }
}

// =============================================================================================
// MFM specifics and the 2019 HLLC variant
// =============================================================================================

TEST(RiemannMfm, ZeroMassFluxAndPvrsPressure) {
  Rng rng;
  for (int trial = 0; trial < 300; ++trial) {
    const double g = trial % 2 ? kGamma14 : kGamma53;
    const RiemannState L = rng.state(1.0), R = rng.state(1.0);  // face frame
    const Vec3 n = rng.unit(), v_f = rng.vec(1.0);
    const double uL = dot(L.v, n), uR = dot(R.v, n);
    const double aL = std::sqrt(g * L.P / L.rho), aR = std::sqrt(g * R.P / R.rho);
    if (2.0 * (aL + aR) / (g - 1.0) <= uR - uL) continue;  // vacuum: tested below
    // PHYSICS §2.6, written out independently.
    const double pstar = std::max(0.0, 0.5 * (L.P + R.P) - 0.125 * (uR - uL) * (L.rho + R.rho) * (aL + aR));
    auto q = [&](double P) {
      return (pstar <= P || P == 0.0) ? 1.0 : std::sqrt(1.0 + (g + 1.0) / (2.0 * g) * (pstar / P - 1.0));
    };
    const double SL = uL - aL * q(L.P), SR = uR + aR * q(R.P);
    const double Sstar =
        (R.P - L.P + L.rho * uL * (SL - uL) - R.rho * uR * (SR - uR)) / (L.rho * (SL - uL) - R.rho * (SR - uR));
    const Flux F = riemann_flux_mfm(L, R, n, v_f, g);
    EXPECT_EQ(F.mass, 0.0);
    const double scale = 1.0 + pstar;
    EXPECT_NEAR(norm(F.momentum - pstar * n), 0.0, 1e-13 * scale);
    EXPECT_NEAR(F.energy, pstar * (Sstar + dot(v_f, n)), 1e-12 * scale * (1 + std::abs(Sstar)));
    const WaveEstimates w = wave_estimates(L, R, n, g);
    EXPECT_NEAR(w.pstar, pstar, 1e-13 * scale);
    EXPECT_NEAR(w.SL, SL, 1e-13 * (1 + std::abs(SL)));
    EXPECT_NEAR(w.SR, SR, 1e-13 * (1 + std::abs(SR)));
    EXPECT_NEAR(w.Sstar, Sstar, 1e-12 * (1 + std::abs(Sstar)));
    // p* is PVRS, not the HLLC star pressure P_L + rho_L (S_L - u_L)(S* - u_L) (they differ).
  }
  // Toro test 1: PVRS gives 0.55, while the exact p* is 0.30313.
  const Flux F = riemann_flux_mfm(to3d(kToro[0].L), to3d(kToro[0].R), kX, {}, kGamma14);
  EXPECT_DOUBLE_EQ(F.momentum.x, 0.55);
}

TEST(RiemannHllc, Swift2019DiffersOnlyByTheDocumentedFactor) {
  // Toro's and SWIFT@2019's U*_K - U_K differ only on the (S* - u_K) terms, by the factor
  // rho*_K / rho_K = (S_K - u_K)/(S_K - S*): with dF = F - F_K - S_K (rho*_K - rho_K)(1, w_K, e_K),
  // dF_toro = dF_2019 * (S_K - u_K)/(S_K - S*) for momentum and energy; the mass flux is equal.
  Rng rng;
  int subsonic = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double g = kGamma53;
    const RiemannState L = rng.state(1.0), R = rng.state(1.0);
    const Vec3 n = rng.unit();
    const Vec3 v_f{};  // compare in the face frame
    const WaveEstimates w = wave_estimates(L, R, n, g);
    const double aL = w.aL, aR = w.aR;
    if (2.0 * (aL + aR) / (g - 1.0) <= w.uR - w.uL) continue;
    const Flux Ft = riemann_flux_mfv(L, R, n, v_f, g, HllcVariant::toro);
    const Flux F9 = riemann_flux_mfv(L, R, n, v_f, g, HllcVariant::swift2019);
    const bool left = w.Sstar >= 0.0;
    const RiemannState& K = left ? L : R;
    const double SK = left ? w.SL : w.SR, uK = left ? w.uL : w.uR;
    const bool star = left ? SK < 0.0 : SK > 0.0;
    if (!star) {  // supersonic: both are the upwind Euler flux
      expect_flux_near(Ft, F9, 0.0, 0.0, "supersonic");
      expect_flux_near(Ft, euler_flux(K, n, g), 1e-15, 1.0, "supersonic");
      continue;
    }
    ++subsonic;
    const double ratio = (SK - uK) / (SK - w.Sstar);
    const double drho = K.rho * (ratio - 1.0);
    const double eK = K.P / ((g - 1.0) * K.rho) + 0.5 * norm2(K.v);
    const Flux FK = euler_flux(K, n, g);
    const Flux common{SK * drho, SK * drho * K.v, SK * drho * eK};
    const Flux dt = Ft - FK - common, d9 = F9 - FK - common;
    EXPECT_NEAR(Ft.mass, F9.mass, 1e-15 * (1 + std::abs(Ft.mass)));
    // dF_2019 = S_K rho_K (S* - u_K) (n, S* + P_K/(rho_K (S_K - u_K))), as PHYSICS §2.7 writes it.
    const double c9 = SK * K.rho * (w.Sstar - uK);
    EXPECT_NEAR(norm(d9.momentum - c9 * n), 0.0, 1e-12 * (1 + std::abs(c9)));
    EXPECT_NEAR(d9.energy, c9 * (w.Sstar + K.P / (K.rho * (SK - uK))), 1e-12 * (1 + std::abs(d9.energy)));
    EXPECT_NEAR(norm(dt.momentum - ratio * d9.momentum), 0.0, 1e-12 * (1 + norm(dt.momentum)));
    EXPECT_NEAR(dt.energy, ratio * d9.energy, 1e-12 * (1 + std::abs(dt.energy)));
  }
  EXPECT_GT(subsonic, 100);
  // MFM does not depend on the variant: it has no variant parameter at all.
}

// =============================================================================================
// Vacuum
// =============================================================================================

TEST(RiemannVacuum, MfmFluxIsZero) {
  const RiemannState gas{1.0, {0.3, 0.1, 0.0}, 1.0}, vac{0.0, {}, 0.0};
  const Vec3 n = kX, v_f{0.2, 0.0, 0.1};
  for (const auto& [L, R] : {std::pair{gas, vac}, std::pair{vac, gas}, std::pair{vac, vac}}) {
    const Flux F = riemann_flux_mfm(L, R, n, v_f, kGamma53);
    EXPECT_EQ(F.mass, 0.0);
    EXPECT_EQ(norm(F.momentum), 0.0);
    EXPECT_EQ(F.energy, 0.0);
  }
  // Generated vacuum: 2 (a_L + a_R)/(gamma - 1) <= u_R - u_L.
  const double a = std::sqrt(kGamma53);
  const double u = 2.0 * a / (kGamma53 - 1.0);
  const Flux F = riemann_flux_mfm({1.0, -u * n, 1.0}, {1.0, u * n, 1.0}, n, v_f, kGamma53);
  EXPECT_EQ(F.energy, 0.0);
  EXPECT_EQ(norm(F.momentum), 0.0);
}

TEST(RiemannVacuum, MfvUsesTheExactVacuumSolution) {
  const double g = kGamma14;
  const double a = std::sqrt(g);
  const Vec3 n = Vec3{0, 0.6, 0.8};
  const Vec3 v_f{0.1, -0.2, 0.3};
  const RiemannState vac{0.0, {}, 0.0};
  // Gas at rest (face frame) on the left, vacuum on the right: fan state at the face.
  {
    const Vec3 vt{1.0, 0.0, 0.0};  // tangential velocity, orthogonal to n
    const RiemannState gas{1.0, vt, 1.0};
    const double base = 2.0 / (g + 1.0);
    const double rho = std::pow(base, 2.0 / (g - 1.0)), u = base * a;
    const double P = std::pow(base, 2.0 * g / (g - 1.0));
    const RiemannState fan{rho, vt + u * n, P};  // face frame
    const Flux ref = deboost(euler_flux(fan, n, g), v_f);
    const Flux F = riemann_flux_mfv(gas, vac, n, v_f, g);
    expect_flux_near(F, ref, 1e-14, 1.0, "left gas");
    EXPECT_GT(F.mass, 0.0);  // gas flows into the vacuum
    expect_flux_near(riemann_flux_mfv(gas, vac, n, v_f, g, HllcVariant::swift2019), F, 0.0, 0.0);
    expect_flux_near(exact_godunov_flux(gas, vac, n, v_f, g), F, 1e-15, 1.0, "exact");
    // Mirror: vacuum on the left.
    expect_flux_near(riemann_flux_mfv(vac, gas, -n, v_f, g), -F, 1e-14, 1.0, "right gas");
  }
  // Left gas moving away from the face faster than its escape speed: vacuum at the face.
  {
    const RiemannState gas{1.0, -(2.0 * a / (g - 1.0) + 0.1) * n, 1.0};
    const Flux F = riemann_flux_mfv(gas, vac, n, v_f, g);
    EXPECT_EQ(F.mass, 0.0);
    EXPECT_EQ(F.energy, 0.0);
    EXPECT_EQ(norm(F.momentum), 0.0);
  }
  // Left gas moving supersonically towards the vacuum: the face sees the left state.
  {
    const RiemannState gas{1.0, 2.0 * a * n + Vec3{0.5, 0, 0}, 1.0};
    expect_flux_near(riemann_flux_mfv(gas, vac, n, v_f, g), deboost(euler_flux(gas, n, g), v_f), 1e-15, 1.0,
                     "supersonic");
  }
  // Generated vacuum between two gases: zero flux; both vacuum: zero flux.
  {
    const double u = 2.0 * a / (g - 1.0) + 0.1;
    const Flux F = riemann_flux_mfv({1.0, -u * n, 1.0}, {0.5, u * n, 0.3}, n, v_f, g);
    EXPECT_EQ(F.mass, 0.0);
    EXPECT_EQ(F.energy, 0.0);
    const Flux F0 = riemann_flux_mfv(vac, vac, n, v_f, g);
    EXPECT_EQ(F0.mass, 0.0);
    EXPECT_EQ(F0.energy, 0.0);
    EXPECT_EQ(norm(F0.momentum), 0.0);
  }
}

TEST(RiemannVacuum, DegenerateStatesGiveFiniteFluxes) {
  // Pressureless gas, vacuum, extreme ratios and near-vacuum: every solver returns a finite flux,
  // MFM never moves mass, and p* >= 0.
  Rng rng;
  const std::array<RiemannState, 4> special = {{
      {0.0, {}, 0.0},               // vacuum
      {1.0, {0.5, 0.0, 0.0}, 0.0},  // cold gas
      {1e-12, {0.0, 0.0, 0.0}, 1e-12},
      {1.0, {-3.0, 0.0, 0.0}, 1e-10},
  }};
  for (int trial = 0; trial < 2000; ++trial) {
    RiemannState L{rng.log_uniform(1e-8, 1e8), rng.vec(10.0), rng.log_uniform(1e-8, 1e8)};
    RiemannState R{rng.log_uniform(1e-8, 1e8), rng.vec(10.0), rng.log_uniform(1e-8, 1e8)};
    if (trial % 4 == 1) L = special[(trial / 4) % 4];
    if (trial % 4 == 2) R = special[(trial / 4) % 4];
    const Vec3 n = trial % 3 ? rng.unit() : kX;
    const Vec3 v_f = rng.vec(1.0);
    for (Solver s : kAllSolvers) {
      const Flux F = lab_flux(s, L, R, n, v_f, kGamma53);
      EXPECT_TRUE(flux_finite(F)) << "solver " << static_cast<int>(s) << " trial " << trial;
      if (s == Solver::mfm) {
        EXPECT_EQ(F.mass, 0.0);
      }
    }
  }
  // Two colliding cold (pressureless) streams: finite.
  const RiemannState a{1.0, {1.0, 0, 0}, 0.0}, b{2.0, {-1.0, 0, 0}, 0.0};
  for (Solver s : kAllSolvers) EXPECT_TRUE(flux_finite(lab_flux(s, a, b, kX, {}, kGamma53)));
}

// GIZMO-MFV's cold collapse (stress/README.md): the thermal-energy floor halves a surface
// particle's E at every kick, its face pressure falls to a denormal 4e-313 next to gas at 2.6e-4,
// p*/P_K overflowed, a_K q_K = inf made S* and the mass flux NaN, and one NaN mass made every
// gravity acceleration NaN. The wave speed is now finite and continuous as P_K -> 0+: the flux
// against a denormal pressure equals the one against 1e-290 (where nothing overflows) to
// round-off, for both sides and every solver.
TEST(RiemannHllc, DenormalPressureNextToHotGasGivesFiniteFlux) {
  const Vec3 n = Vec3{1, 2, 2} * (1.0 / 3.0);
  const Vec3 v_f{0.01, -0.02, 0.0};
  const RiemannState hot{0.1937, 0.004 * n, 2.6e-4};
  for (const bool cold_on_right : {true, false}) {
    auto cold = [&](double P) { return RiemannState{0.1642, -0.008 * n, P}; };
    for (Solver s : kAllSolvers) {
      auto flux = [&](double P) {
        return cold_on_right ? lab_flux(s, hot, cold(P), n, v_f, kGamma53)
                             : lab_flux(s, cold(P), hot, n, v_f, kGamma53);
      };
      const Flux denormal = flux(4.12605e-313), tiny = flux(1e-290);
      ASSERT_TRUE(flux_finite(denormal)) << "solver " << static_cast<int>(s);
      expect_flux_near(denormal, tiny, 1e-12, 1.0, "denormal pressure");
      if (s != Solver::mfm) {
        EXPECT_NE(denormal.mass, 0.0);  // the compression moves mass
      }
    }
  }
  // The wave speed itself: a_K q_K -> sqrt(gamma c p* / rho_K) as P_K -> 0+, c = (gamma+1)/(2 gamma).
  const double pstar = 1.5e-4, rho = 0.1642;
  const double limit = std::sqrt(0.5 * (kGamma53 + 1.0) * pstar / rho);
  const double a = std::sqrt(kGamma53 * 4e-313 / rho);
  const double q = std::sqrt(1.0 + 0.5 * (kGamma53 + 1.0) / kGamma53 * (pstar / 4e-313 - 1.0));
  EXPECT_FALSE(std::isfinite(a * q));
  EXPECT_NEAR(shock_speed(a, q, 4e-313, rho, pstar, kGamma53), limit, 1e-15 * limit);
  EXPECT_EQ(shock_speed(0.5, 2.0, 0.1, rho, pstar, kGamma53), 1.0);  // finite: unchanged
}
