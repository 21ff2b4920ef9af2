// Tests of the GIZMO schemes (hydro/gizmo/; docs/physics.md 2.5-2.7): gradients, slope limiters,
// face geometry, and whole-engine runs for conservation and equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "gravity/gravity_stage.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"
#include "hydro/gizmo/slope_limiters.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim_helpers.hpp"

using namespace arena;
using namespace arena::gizmo;
using Wendland = kernels::WendlandC2;

namespace {

// ---- a brute-force harness for the density and gradient loops (open box, fixed h) ------------
struct Cloud {
  std::vector<GizmoPart> parts;
  double dx = 0;
  int n = 0;
  std::vector<bool> interior;  // support entirely inside the cloud
};

Cloud jittered_cloud(int n, double jitter, unsigned seed) {
  Cloud c;
  c.n = n;
  c.dx = 1.0 / n;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double h = 1.2348 * c.dx, H = Wendland::gamma * h;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        GizmoPart p;
        p.x = {(i + 0.5) * c.dx, (j + 0.5) * c.dx, (k + 0.5) * c.dx};
        for (int a = 0; a < 3; ++a) p.x[a] += jitter * c.dx * uniform(rng);
        p.h = h;
        p.m = c.dx * c.dx * c.dx;
        c.parts.push_back(p);
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside = inside && p.x[a] > H + c.dx && p.x[a] < 1.0 - H - c.dx;
        c.interior.push_back(inside);
      }
  return c;
}

template <class Fn>
void for_each_gather_pair(Cloud& c, std::size_t i, Fn&& fn) {
  GizmoPart& pi = c.parts[i];
  const double h_inv = 1.0 / pi.h, H = Wendland::gamma * pi.h;
  for (std::size_t j = 0; j < c.parts.size(); ++j) {
    if (j == i) continue;
    const Vec3 dx = pi.x - c.parts[j].x;
    const double r = norm(dx);
    if (r >= H) continue;
    fn(c.parts[j], DensityPair{dx, r, kernels::evaluate<Wendland>(r, h_inv)});
  }
}

void density_loop(Cloud& c) {
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    GizmoPart& p = c.parts[i];
    GizmoMfm::density_reset(p);
    GizmoMfm::density_self(p, kernels::self_value<Wendland>(1.0 / p.h), 0.0);
    for_each_gather_pair(c, i,
                         [&](const GizmoPart& pj, const DensityPair& pair) { GizmoMfm::density_pair(p, pj, pair); });
    GizmoMfm::density_finish(p, {});
    while (GizmoMfm::reduce_w_corr(p)) {
    }
  }
}

// Params without the cell limiter: the gradients as the sums give them.
Params unlimited() {
  Params params;
  params.cell_limiter = false;
  return params;
}

// Sets the primitives from a field phi_k(x) (k = 0 rho, 1-3 w, 4 P) and runs the gradient loop
// (with the cell limiter when `params` say so).
template <class Field>
void gradient_loop(Cloud& c, Field&& field, const Params& params) {
  for (auto& p : c.parts) {
    p.rho = field(p.x, 0);
    p.w = {field(p.x, 1), field(p.x, 2), field(p.x, 3)};
    p.P = field(p.x, 4);
  }
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    GizmoPart& p = c.parts[i];
    auto sums = GizmoMfm::gradient_begin(p);
    for_each_gather_pair(c, i, [&](const GizmoPart& pj, const DensityPair& pair) {
      GizmoMfm::gradient_pair(sums, p, GizmoMfm::gradient_source(pj), pair);
    });
    GizmoMfm::gradient_finish(p, sums, params);
  }
}

const std::array<Vec3, 5> kSlopes = {Vec3{0.3, -0.2, 0.7}, Vec3{1.0, 0.5, -0.25}, Vec3{-2.0, 0.1, 0.3},
                                     Vec3{0.0, 0.0, 1.5}, Vec3{-0.4, 0.9, 0.2}};
double linear_field(const Vec3& x, int k) { return 1.0 + 0.1 * k + dot(kSlopes[k], x); }

// ---- whole-engine runs -------------------------------------------------------------------------
template <class S>
std::vector<GizmoPart> run(const InitialConditions& ic, const RunConfig& config, const Params& params = {}) {
  Simulation<S, Wendland> sim(config, params, ic, {});
  sim.initialise();
  while (!sim.finished()) sim.step();
  auto parts = sim.particles();
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return parts;
}

// Lattice with a seeded subsonic velocity field and a warm spot (as test_simulation's stirred box).
struct ConservedTotals {
  double mass = 0, energy = 0;
  Vec3 momentum;
  double momentum_scale = 0;
};
template <class S>
ConservedTotals totals_of(const std::vector<GizmoPart>& parts) {
  ConservedTotals t;
  for (const auto& p : parts) {
    t.mass += p.m;
    t.momentum += p.momentum;
    t.momentum_scale += norm(p.momentum);
    t.energy += p.energy + 0.5 * (p.m > 0 ? norm2(p.momentum) / p.m : 0.0);
  }
  return t;
}
ConservedTotals totals_of_ic(const InitialConditions& ic) {
  ConservedTotals t;
  for (std::size_t i = 0; i < ic.x.size(); ++i) {
    t.mass += ic.m[i];
    t.momentum += ic.m[i] * ic.v[i];
    t.momentum_scale += ic.m[i] * norm(ic.v[i]);
    t.energy += ic.m[i] * (ic.u[i] + 0.5 * norm2(ic.v[i]));
  }
  return t;
}

}  // namespace

// ---- gradients ----------------------------------------------------------------------------------
TEST(GizmoGradients, ExactForLinearFieldsOnJitteredLattice) {
  auto cloud = jittered_cloud(12, 0.2, 5);
  density_loop(cloud);
  gradient_loop(cloud, linear_field, unlimited());
  int checked = 0;
  for (std::size_t i = 0; i < cloud.parts.size(); ++i) {
    if (!cloud.interior[i]) continue;
    const auto& p = cloud.parts[i];
    ASSERT_TRUE(well_behaved(p)) << "condition " << p.condition;
    ASSERT_LE(p.condition, max_condition_number);
    for (int k = 0; k < n_primitives; ++k)
      for (int a = 0; a < 3; ++a) ASSERT_NEAR(p.gradient[k][a], kSlopes[k][a], 1e-10) << "field " << k;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(GizmoGradients, SphFallbackWhenIllBehaved) {
  auto cloud = jittered_cloud(12, 0.2, 5);
  density_loop(cloud);
  for (auto& p : cloud.parts) p.w_corr = 0.45;  // as after 7 reductions
  gradient_loop(cloud, linear_field, unlimited());
  for (std::size_t i = 0; i < cloud.parts.size(); ++i) {
    if (!cloud.interior[i]) continue;
    const auto& p = cloud.parts[i];
    // The SPH estimate is only approximate: right direction and magnitude within a factor ~2.
    for (int k = 0; k < n_primitives; ++k) {
      EXPECT_GT(dot(p.gradient[k], kSlopes[k]), 0.5 * norm2(kSlopes[k]));
      EXPECT_LT(norm(p.gradient[k]), 2.0 * norm(kSlopes[k]));
    }
  }
}

TEST(GizmoGeometry, SingularMatrixIsIllConditioned) {
  Mat3 E, B;
  E(0, 0) = 1;
  E(1, 1) = 1;  // rank 2
  EXPECT_TRUE(std::isinf(invert_with_condition(E, B)));
  for (double x : B.a) EXPECT_EQ(x, 0.0);
  GizmoPart p;
  p.condition = std::numeric_limits<double>::infinity();
  int reductions = 0;
  while (reduce_w_corr(p)) ++reductions;
  EXPECT_EQ(reductions, 7);  // 0.9^7 = 0.478 < 0.5: falls back to SPH gradients and areas
  EXPECT_FALSE(well_behaved(p));
  Mat3 I;
  I(0, 0) = I(1, 1) = I(2, 2) = 2.0;
  EXPECT_NEAR(invert_with_condition(I, B), 1.0, 1e-15);
}

// ---- cell limiter ---------------------------------------------------------------------------------
namespace {
double rough_field(const Vec3& x, int k) {
  const double step = x.x > 0.5 ? 2.0 : 1.0;
  return (k == 0 || k == 4) ? step + 0.3 * std::sin(40.0 * x.y + k) : std::sin(25.0 * x.z + 3.0 * k) * step;
}

// Reconstructed values phi_i + grad phi_i . (x_j - x_i) at each gather neighbour j, with the
// extrema of phi_k over those neighbours (found here by brute force: the gradient loop keeps none).
template <class Check>
void for_each_reconstruction(Cloud& c, Check&& check) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    const GizmoPart& pi = c.parts[i];
    std::array<double, n_primitives> lo, hi;
    lo.fill(inf), hi.fill(-inf);
    for_each_gather_pair(c, i, [&](const GizmoPart& pj, const DensityPair&) {
      for (int k = 0; k < n_primitives; ++k)
        lo[k] = std::min(lo[k], primitive(pj, k)), hi[k] = std::max(hi[k], primitive(pj, k));
    });
    for_each_gather_pair(c, i, [&](const GizmoPart&, const DensityPair& pair) {
      for (int k = 0; k < n_primitives; ++k)
        check(pi, k, primitive(pi, k) - dot(pi.gradient[k], pair.dx), lo[k], hi[k]);
    });
  }
}
}  // namespace

// The gradient loop ends with the cell limiter: every reconstruction at a neighbour lies within
// the neighbours' extrema (and i's own value with limiter_include_self).
TEST(GizmoCellLimiter, ReconstructionStaysWithinNeighbourExtrema) {
  for (bool include_self : {false, true}) {
    auto cloud = jittered_cloud(10, 0.2, 7);
    density_loop(cloud);
    Params params;
    params.limiter_include_self = include_self;
    gradient_loop(cloud, rough_field, params);
    int checked = 0;
    for_each_reconstruction(cloud, [&](const GizmoPart& p, int k, double value, double phi_min, double phi_max) {
      const double phi = primitive(p, k);
      const bool extremum = phi < phi_min || phi > phi_max;
      if (extremum && !include_self) return;  // alpha < 0 there, tested below
      const double lo = std::min(phi_min, phi), hi = std::max(phi_max, phi);
      const double tol = 1e-12 * (1 + std::abs(phi));
      ASSERT_GE(value, lo - tol) << "field " << k << " include_self " << include_self;
      ASSERT_LE(value, hi + tol) << "field " << k << " include_self " << include_self;
      ++checked;
    });
    EXPECT_GT(checked, 10000);
  }
  // Without the limiter the rough field's reconstructions overshoot.
  auto cloud = jittered_cloud(10, 0.2, 7);
  density_loop(cloud);
  gradient_loop(cloud, rough_field, unlimited());
  int overshoots = 0;
  for_each_reconstruction(cloud, [&](const GizmoPart&, int, double value, double phi_min, double phi_max) {
    overshoots += value < phi_min || value > phi_max;
  });
  EXPECT_GT(overshoots, 100);
}

TEST(GizmoCellLimiter, AlphaRules) {
  Vec3 g{3, 0, 4};                                                     // |g| = 5
  EXPECT_DOUBLE_EQ(limit_cell_gradient(g, 1.0, 0.0, 10.0, 0.1), 1.0);  // g r = 0.5: within range
  EXPECT_EQ(g.x, 3.0);
  g = {3, 0, 4};
  EXPECT_DOUBLE_EQ(limit_cell_gradient(g, 1.0, 0.0, 1.25, 0.1), 0.5);  // (phi_max - phi)/(g r)
  EXPECT_DOUBLE_EQ(g.z, 2.0);
  // Local maximum with phi excluded from the extrema: alpha < 0 flips the gradient (SWIFT).
  g = {3, 0, 4};
  const double alpha = limit_cell_gradient(g, 2.0, 0.0, 1.9, 1.0);
  EXPECT_NEAR(alpha, -0.1 / 5.0, 1e-15);
  EXPECT_LT(g.x, 0.0);
  // Zero gradient is skipped.
  g = {};
  EXPECT_EQ(limit_cell_gradient(g, 2.0, 0.0, 1.0, 1.0), 1.0);
}

// ---- face limiter -----------------------------------------------------------------------------------
TEST(GizmoFaceLimiter, SignRules) {
  // phi_max = 0 gives phi+ = delta1 (0 counts as positive).
  EXPECT_DOUBLE_EQ(face_limiter_bounds(0.0, -1.0).plus, 0.5);
  // phi_min = 0 with delta1 > 0 gives phi- = 0.
  EXPECT_EQ(face_limiter_bounds(0.0, 1.0).minus, 0.0);
  // Positive pair: phi_min - delta1 would change sign, so phi- = phi_min / (1 + delta1/|phi_min|).
  EXPECT_DOUBLE_EQ(face_limiter_bounds(1.0, 5.0).minus, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(face_limiter_bounds(1.0, 5.0).plus, 7.0);
  // Negative pair: phi_max + delta1 would change sign, so phi+ = phi_max / (1 + delta1/|phi_max|).
  EXPECT_DOUBLE_EQ(face_limiter_bounds(-1.0, -5.0).plus, -1.0 / 3.0);
  EXPECT_DOUBLE_EQ(face_limiter_bounds(-1.0, -5.0).minus, -7.0);
  // Mixed signs: both shifts keep their sign.
  EXPECT_DOUBLE_EQ(face_limiter_bounds(-1.0, 1.0).plus, 2.0);
  EXPECT_DOUBLE_EQ(face_limiter_bounds(-1.0, 1.0).minus, -2.0);
  // Exactly reaching zero keeps the shifted value (+0 has the sign of a positive number).
  EXPECT_EQ(face_limiter_bounds(1.0, 3.0).minus, 0.0);
}

TEST(GizmoFaceLimiter, ClampsTheReconstruction) {
  // phi_i < phi_j: phi_f = max(phi-, min(phi_bar + delta2, phi0)); phi_bar = 2, delta2 = 0.5.
  EXPECT_DOUBLE_EQ(limit_face_value(1.0, 3.0, 10.0, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(limit_face_value(1.0, 3.0, 1.7, 0.5), 1.7);
  EXPECT_DOUBLE_EQ(limit_face_value(1.0, 3.0, -10.0, 0.5), 0.0);  // phi- = 1 - 1 = 0
  // phi_i > phi_j: phi_f = min(phi+, max(phi_bar - delta2, phi0)); phi_bar = 2, delta2 = 0.5.
  EXPECT_DOUBLE_EQ(limit_face_value(3.0, 1.0, -10.0, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(limit_face_value(3.0, 1.0, 2.2, 0.5), 2.2);
  EXPECT_DOUBLE_EQ(limit_face_value(3.0, 1.0, 10.0, 0.5), 4.0);  // phi+ = 3 + 1
  // Equal values: the face value is phi_i whatever the gradient.
  EXPECT_EQ(limit_face_value(2.0, 2.0, 7.0, 0.3), 2.0);
  // A positive quantity stays positive.
  EXPECT_GT(limit_face_value(1.0, 5.0, -3.0, 0.5), 0.0);
}

// ---- face area and the pair flux ---------------------------------------------------------------------
// A jittered cloud with rough primitives and gradients, its particles moving against the fluid,
// ready for the MFV flux loop.
namespace {
Cloud flux_ready_cloud(unsigned seed, const Params& params) {
  auto cloud = jittered_cloud(10, 0.2, seed);
  density_loop(cloud);
  gradient_loop(cloud, rough_field, params);
  for (auto& p : cloud.parts) {
    // Particle and fluid velocities differ by a non-uniform field, so that a term using the
    // wrong one of the two shows in the batch-against-pairs comparison.
    p.v = p.w + Vec3{0.05, -0.02, 0.01} + 0.1 * (p.x - Vec3{0.5, 0.5, 0.5});
    p.m = p.rho * p.volume;
    update_sound_speed(p);
    GizmoMfv::prepare_force(p, params, 0.0);
  }
  return cloud;
}
}  // namespace

// Every force pair of particle i against the cloud (brute force), then its end_force.
template <class S>
GizmoPart forces_on(const Cloud& cloud, std::size_t i, const Params& params) {
  GizmoPart pi = cloud.parts[i];
  for (std::size_t j = 0; j < cloud.parts.size(); ++j) {
    const GizmoPart& pj = cloud.parts[j];
    const Vec3 dx = pi.x - pj.x;
    const double r = norm(dx);
    if (j == i || r >= Wendland::gamma * pi.h) continue;
    const auto Wi = kernels::evaluate<Wendland>(r, 1.0 / pi.h), Wj = kernels::evaluate<Wendland>(r, 1.0 / pj.h);
    S::force_pair(pi, pj, ForcePair{dx, r, 1.0 / r, Wi.dw_dr, Wj.dw_dr, Wi.w, Wj.w}, params);
  }
  S::end_force(pi);
  return pi;
}

// The h rate is h/3 times the SPH divergence of the PARTICLE velocities (SWIFT's dvdr uses p->v;
// the particles, and so h, move with v, not with the fluid velocity w the drift predicts). A
// homologous particle motion v = a (x - c) over fluid at rest in the opposite sense, w = -v,
// must give dh/dt = +a h, for MFM and for MFV.
template <class S>
void check_h_rate_follows_particles() {
  Params params;
  auto cloud = jittered_cloud(10, 0.05, 21);
  density_loop(cloud);
  gradient_loop(
      cloud, [](const Vec3&, int k) { return k == 0 || k == 4 ? 1.0 : 0.0; }, params);
  const double a = 0.3;
  const Vec3 c{0.5, 0.5, 0.5};
  for (auto& p : cloud.parts) {
    p.v = a * (p.x - c);
    p.w = -1.0 * p.v;
    update_sound_speed(p);
    S::prepare_force(p, params, 0.0);
  }
  int checked = 0;
  for (std::size_t i = 0; i < cloud.parts.size(); ++i) {
    if (!cloud.interior[i]) continue;
    const GizmoPart pi = forces_on<S>(cloud, i, params);
    EXPECT_NEAR(pi.dh_dt, a * pi.h, 0.1 * a * pi.h) << "particle " << i;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(GizmoFlux, HRateFollowsParticleVelocitiesMfm) { check_h_rate_follows_particles<GizmoMfm>(); }
TEST(GizmoFlux, HRateFollowsParticleVelocitiesMfv) { check_h_rate_follows_particles<GizmoMfv>(); }

// The gravity time step of a GIZMO particle sees gravity alone (as SWIFT's, which passes no hydro
// acceleration for GIZMO): a strong flux must not shorten it. An SPH particle's includes a_hydro.
TEST(GizmoFlux, GravityTimestepIgnoresTheFluxes) {
  Params params;
  auto cloud = flux_ready_cloud(17, params);
  const std::size_t i = (5 * 10 + 5) * 10 + 5;
  GizmoPart pi = forces_on<GizmoMfv>(cloud, i, params);
  pi.a_grav = {0, 0, -2};
  ASSERT_GT(norm(pi.dp_dt) / pi.m, 10 * norm(pi.a_grav)) << "the flux dominates gravity";
  RunConfig config;
  const GravityStage gravity(config);
  const double expected = std::sqrt(2 * config.gravity_eta * config.gravity_softening / 2.0);
  EXPECT_DOUBLE_EQ(gravity.timestep(pi), expected);
  PressureEnergyPart sph;
  sph.a_grav = pi.a_grav;
  sph.a_hydro = {0, 0, -6};
  EXPECT_DOUBLE_EQ(gravity.timestep(sph), std::sqrt(2 * config.gravity_eta * config.gravity_softening / 8.0));
}

TEST(GizmoFlux, PairFluxIsAntisymmetric) {
  Params params;
  auto cloud = flux_ready_cloud(11, params);
  // Pick an interior pair and compare the two one-sided updates.
  const std::size_t i = (5 * 10 + 5) * 10 + 5, j = i + 1;
  auto& a = cloud.parts[i];
  auto& b = cloud.parts[j];
  const Vec3 dx = a.x - b.x;
  const double r = norm(dx);
  const auto Wa = kernels::evaluate<Wendland>(r, 1.0 / a.h), Wb = kernels::evaluate<Wendland>(r, 1.0 / b.h);
  GizmoPart a1 = a, b1 = b;
  GizmoMfv::force_pair(a1, b, ForcePair{dx, r, 1.0 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w}, params);
  GizmoMfv::force_pair(b1, a, ForcePair{-dx, r, 1.0 / r, Wb.dw_dr, Wa.dw_dr, Wb.w, Wa.w}, params);
  const Vec3 A = face_area(a, b, ForcePair{dx, r, 1.0 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w});
  EXPECT_LT(dot(A, dx), 0.0) << "the normal points from i to j";
  EXPECT_NE(a1.dm_dt, 0.0);
  EXPECT_NEAR(a1.dm_dt, -b1.dm_dt, 1e-14 * std::abs(a1.dm_dt));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a1.dp_dt[k], -b1.dp_dt[k], 1e-13 * norm(a1.dp_dt));
  // Total energy rate: dE + u.dp - |u|^2 dm / 2 (u = w for MFV) is antisymmetric.
  const double ea = a1.dE_dt + dot(a.w, a1.dp_dt) - 0.5 * norm2(a.w) * a1.dm_dt;
  const double eb = b1.dE_dt + dot(b.w, b1.dp_dt) - 0.5 * norm2(b.w) * b1.dm_dt;
  EXPECT_NEAR(ea, -eb, 1e-13 * std::abs(ea));
}

// The engine evaluates a pair of two active particles once (Simulation::symmetric_force_stage):
// j's share must be what j's own evaluation of the pair adds to its rates.
TEST(GizmoFlux, SharedEvaluationGivesBothSides) {
  Params params;
  auto cloud = flux_ready_cloud(12, params);
  const std::size_t i = (5 * 10 + 5) * 10 + 5, j = i + 10;
  const auto& a = cloud.parts[i];
  const auto& b = cloud.parts[j];
  const Vec3 dx = a.x - b.x;
  const double r = norm(dx);
  const auto Wa = kernels::evaluate<Wendland>(r, 1.0 / a.h), Wb = kernels::evaluate<Wendland>(r, 1.0 / b.h);
  GizmoPart a_one = a, a_both = a, b_one = b, b_shared = b;
  GizmoMfv::force_pair(a_one, b, ForcePair{dx, r, 1.0 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w}, params);
  GizmoMfv::force_pair(b_one, a, ForcePair{-dx, r, 1.0 / r, Wb.dw_dr, Wa.dw_dr, Wb.w, Wa.w}, params);
  GizmoMfv::PairShare share;
  GizmoMfv::force_pair_both(a_both, b, ForcePair{dx, r, 1.0 / r, Wa.dw_dr, Wb.dw_dr, Wa.w, Wb.w}, params, share);
  GizmoMfv::receive_pair(b_shared, share);
  EXPECT_EQ(a_both.dm_dt, a_one.dm_dt) << "i's own side is unchanged";
  EXPECT_EQ(a_both.dE_dt, a_one.dE_dt);
  ASSERT_NE(b_one.dm_dt, 0.0);
  const auto close = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y)); };
  EXPECT_PRED2(close, b_shared.dm_dt, b_one.dm_dt);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b_shared.dp_dt[k], b_one.dp_dt[k], 1e-12 * norm(b_one.dp_dt));
  EXPECT_PRED2(close, b_shared.dE_dt, b_one.dE_dt);
  EXPECT_PRED2(close, b_shared.dh_dt, b_one.dh_dt);
  EXPECT_EQ(b_shared.v_sig, b_one.v_sig);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(b_shared.mass_flux_dx[k], b_one.mass_flux_dx[k], 1e-12 * norm(b_one.mass_flux_dx));
  EXPECT_EQ(share.dm, 0.0) << "receiving clears the share for the next loop";
}

// The SIMD chunk evaluation (gizmo_flux_batch.hpp) against flux_pair pair by pair, with partners
// that take every path: the SPH face (ill-behaved), the h-weighted volumes (volume ratio), a
// vacuum partner (scalar lane), active partners with shares and inactive ones, two chunks.
template <class S>
void check_batch_against_pairs(const Params& params) {
  auto cloud = flux_ready_cloud(13, params);
  const std::size_t i = (5 * 10 + 5) * 10 + 5;
  std::vector<std::size_t> partners;
  for (std::size_t j = 0; j < cloud.parts.size(); ++j) {
    const double r = norm(cloud.parts[i].x - cloud.parts[j].x);
    if (j != i && r < Wendland::gamma * std::max(cloud.parts[i].h, cloud.parts[j].h)) partners.push_back(j);
  }
  ASSERT_GT(partners.size(), static_cast<std::size_t>(ForcePairBatch::capacity)) << "two chunks";
  cloud.parts[partners[3]].w_corr = 0.4;   // SPH face
  cloud.parts[partners[5]].volume *= 8.0;  // volume ratio beyond the limit
  auto& vacuum = cloud.parts[partners[7]];
  vacuum.rho = vacuum.P = vacuum.c = 0;
  vacuum.gradient = {};
  const GizmoPart pi0 = cloud.parts[i];

  GizmoPart by_pairs = pi0, by_batch = pi0;
  std::vector<typename S::PairShare> shares_pairs(cloud.parts.size()), shares_batch(cloud.parts.size());
  ForcePairBatch batch;
  const double hi_inv = 1.0 / pi0.h, Hi = Wendland::gamma * pi0.h;
  auto flush = [&] {
    batch.geometry<Wendland>(hi_inv, Hi * Hi);
    S::force_batch(by_batch, cloud.parts.data(), nullptr, batch, params, shares_batch.data());
    batch.n = 0;
  };
  for (std::size_t k = 0; k < partners.size(); ++k) {
    const std::size_t j = partners[k];
    const GizmoPart& pj = cloud.parts[j];
    const bool both = k % 3 != 0;
    const Vec3 dx = pi0.x - pj.x;
    const double r = norm(dx);
    const auto Wi = r < Hi ? kernels::evaluate<Wendland>(r, hi_inv) : kernels::KernelValue{0, 0, 0};
    const auto Wj = kernels::evaluate<Wendland>(r, 1.0 / pj.h);
    const ForcePair pair{dx, r, 1.0 / r, Wi.dw_dr, Wj.dw_dr, Wi.w, Wj.w};
    if (both)
      S::force_pair_both(by_pairs, pj, pair, params, shares_pairs[j]);
    else
      S::force_pair(by_pairs, pj, pair, params);
    batch.add(static_cast<std::uint32_t>(j), both, dx, norm2(dx), 1.0 / pj.h);
    if (batch.full()) flush();
  }
  if (batch.n > 0) flush();

  const auto expect_close = [](double x, double y, double scale, const char* what) {
    EXPECT_NEAR(x, y, 1e-12 * scale) << what;
  };
  ASSERT_NE(by_pairs.dE_dt, 0.0);
  expect_close(by_batch.v_sig, by_pairs.v_sig, by_pairs.v_sig, "v_sig");
  expect_close(by_batch.dh_dt, by_pairs.dh_dt, std::abs(by_pairs.dh_dt), "dh_dt");
  expect_close(by_batch.dm_dt, by_pairs.dm_dt, std::abs(by_pairs.dm_dt) + 1e-300, "dm_dt");
  expect_close(by_batch.dE_dt, by_pairs.dE_dt, std::abs(by_pairs.dE_dt), "dE_dt");
  for (int a = 0; a < 3; ++a) {
    expect_close(by_batch.dp_dt[a], by_pairs.dp_dt[a], norm(by_pairs.dp_dt), "dp_dt");
    expect_close(by_batch.mass_flux_dx[a], by_pairs.mass_flux_dx[a], norm(by_pairs.mass_flux_dx) + 1e-300,
                 "mass_flux_dx");
  }
  int shared = 0;
  for (const std::size_t j : partners) {
    const auto &x = shares_batch[j], &y = shares_pairs[j];
    shared += y.dE != 0;
    expect_close(x.v_sig, y.v_sig, std::abs(y.v_sig), "share v_sig");
    expect_close(x.dh, y.dh, std::abs(y.dh), "share dh");
    if constexpr (S::has_mass_flux) expect_close(x.dm, y.dm, std::abs(y.dm), "share dm");
    expect_close(x.dE, y.dE, std::abs(y.dE), "share dE");
    for (int a = 0; a < 3; ++a) expect_close(x.dp[a], y.dp[a], norm(y.dp), "share dp");
  }
  EXPECT_GT(shared, 20);
}

TEST(GizmoFlux, BatchMatchesPairByPairMfm) {
  Params params;
  check_batch_against_pairs<GizmoMfm>(params);
  params.face_limiter = false;
  check_batch_against_pairs<GizmoMfm>(params);
}

TEST(GizmoFlux, BatchMatchesPairByPairMfv) {
  Params params;
  check_batch_against_pairs<GizmoMfv>(params);
  params.face_limiter = false;
  check_batch_against_pairs<GizmoMfv>(params);
  params.hllc_variant = HllcVariant::swift2019;
  check_batch_against_pairs<GizmoMfv>(params);
}

// ---- whole-engine runs -------------------------------------------------------------------------------
template <class S>
class GizmoRun : public ::testing::Test {};
using GizmoSchemes = ::testing::Types<GizmoMfm, GizmoMfv>;
TYPED_TEST_SUITE(GizmoRun, GizmoSchemes);

TYPED_TEST(GizmoRun, UniformLatticeStaysAtRest) {
  using S = TypeParam;
  const auto parts = run<S>(test::lattice(8, 2.0, 0.75), test::config_for("gizmo_rest", 0.05));
  for (const auto& p : parts) {
    ASSERT_LT(norm(p.v), 1e-12) << "particle " << p.id;
    ASSERT_NEAR(S::internal_energy(p), 0.75, 1e-12);
    ASSERT_NEAR(p.m, 2.0 / 512, 1e-15);
    ASSERT_NEAR(p.rho, parts[0].rho, 1e-12);  // V = 1/sum W is uniform (not exactly dx^3)
    ASSERT_NEAR(p.P, parts[0].P, 1e-12);
  }
}

// Drift of E + |p|^2/2m over a stirred box with a global step, at C_CFL 0.1 and 0.05.
template <class S>
std::array<double, 2> global_step_drifts(EnergyConversion conversion) {
  const auto ic = test::stirred_box(10);
  const ConservedTotals t0 = totals_of_ic(ic);
  Params params;
  params.energy_conversion = conversion;
  std::array<double, 2> drift{};
  for (int pass = 0; pass < 2; ++pass) {
    auto config = test::config_for("gizmo_conserve", 0.03);
    config.global_timestep = true;
    config.cfl = pass == 0 ? 0.1 : 0.05;
    const auto parts = run<S>(ic, config, params);
    const ConservedTotals t1 = totals_of<S>(parts);
    EXPECT_NEAR(t1.mass, t0.mass, 1e-14 * t0.mass);
    EXPECT_LT(norm(t1.momentum - t0.momentum), 1e-13 * t0.momentum_scale) << norm(t1.momentum - t0.momentum);
    drift[pass] = (t1.energy - t0.energy) / t0.energy;
    std::cout << "[ info ] " << S::name << " global step, conversion " << int(conversion) << ", C_CFL " << config.cfl
              << ": relative drift mass " << (t1.mass - t0.mass) / t0.mass << " momentum "
              << norm(t1.momentum - t0.momentum) / t0.momentum_scale << " energy " << drift[pass] << "\n";
  }
  return drift;
}

// Gizmo.energy_conversion: total (the default). The flux of total energy cancels pairwise
// (PairFluxIsAntisymmetric) and each kick changes E + |p|^2/2m by exactly its flux, so with a
// global step and no gravity the total energy is conserved to round-off.
TYPED_TEST(GizmoRun, GlobalStepConservesMassMomentumEnergy) {
  const auto drift = global_step_drifts<TypeParam>(EnergyConversion::total);
  EXPECT_LT(std::abs(drift[0]), 1e-12);
  EXPECT_LT(std::abs(drift[1]), 1e-12);
}

// SWIFT@2019's conversion (Gizmo.energy_conversion: swift2019) converts with the velocity kick1
// left, before the two half-kicks that apply the rates: each step gains |dp|^2/2m, an error of
// O(dt) over a fixed time (halving C_CFL halves it), always positive.
TYPED_TEST(GizmoRun, Swift2019ConversionGainsFirstOrderEnergy) {
  const auto drift = global_step_drifts<TypeParam>(EnergyConversion::swift2019);
  EXPECT_GT(drift[0], 0.0);
  EXPECT_LT(drift[0], 5e-4);
  EXPECT_GT(drift[1] / drift[0], 0.35);
  EXPECT_LT(drift[1] / drift[0], 0.65);
}

// Hopkins' GIZMO form (predicted): converted with the velocity predicted to the midpoint of the
// half-kicks, an error of second order per run (measured: MFM -1.26e-7, -3.56e-8; MFV -4.20e-7,
// -1.10e-7; SWIFT@2019's conversion +1.8e-4 and +1.9e-4 at C_CFL 0.1).
TYPED_TEST(GizmoRun, PredictedConversionIsSecondOrder) {
  const auto drift = global_step_drifts<TypeParam>(EnergyConversion::predicted);
  EXPECT_LT(std::abs(drift[0]), 1e-5);
  EXPECT_GT(drift[1] / drift[0], 0.15);
  EXPECT_LT(drift[1] / drift[0], 0.35);
}

// The energy error's order in dt with gravity (docs/physics.md 2.5, "Energy conversion of the
// kick"): a self-gravitating sphere, every particle on the same fixed step dt = dt_max (well below
// the hydro and gravity conditions), E_kin + E_therm + E_pot from t = 0 to 0.2, for dt0 and its
// halvings. Returns the drifts in units of E_kin + E_therm + |E_pot| at t = 0.
template <class S>
std::vector<double> collapse_drifts(EnergyConversion conversion, int passes, double dt0) {
  const auto ic = test::lattice_ball(10, 0.45, 0.05);
  Params params;
  params.energy_conversion = conversion;
  std::vector<double> drift(passes);
  for (int pass = 0; pass < passes; ++pass) {
    auto config = test::config_for("gizmo_order", 0.2, dt0 / (1 << pass));
    config.global_timestep = true;
    config.timestep_limiter = false;
    config.gravity = true;
    config.gravity_softening = 0.02;
    config.gravity_theta = 0.0;  // direct summation: no force error that does not converge with dt
    config.gravity_relative_tolerance = 0.0;
    Simulation<S, Wendland> sim(config, params, ic, {});
    sim.initialise();
    auto energy = [](const std::vector<GizmoPart>& parts, double& scale) {
      double kinetic = 0, thermal = 0, potential = 0;
      for (const auto& p : parts) {
        kinetic += p.m > 0 ? 0.5 * norm2(p.momentum) / p.m : 0.0;
        thermal += p.energy;
        potential += 0.5 * p.m * p.potential;
      }
      scale = kinetic + thermal + std::abs(potential);
      return kinetic + thermal + potential;
    };
    double scale = 0, unused = 0;
    const double e0 = energy(sim.particles(), scale);
    while (!sim.finished()) sim.step();
    drift[pass] = (energy(sim.particles(), unused) - e0) / scale;
    std::cout << "[ info ] " << S::name << " collapse, conversion " << int(conversion) << ", dt " << config.dt_max
              << ": energy drift " << drift[pass] << "\n";
  }
  return drift;
}

// With the total form only the leapfrog's gravity error is left, O(dt^2): each halving of dt
// divides MFM's drift by 4 (measured: -2.42e-6, -6.06e-7, -1.52e-7); SWIFT@2019's conversion
// gains O(dt) (+3.9e-4, +2.0e-4). MFV is not tested here: the gravity work of its mass fluxes
// (-dt/2 sum_j F_m,ij x_ij . a_grav) adds an error of its own that is not second order
// (+1.80e-4, +1.62e-4, +1.51e-4; docs/physics.md 2.5).
TEST(GizmoEnergyConversion, EnergyErrorIsSecondOrderInDtWithGravity) {
  const auto total = collapse_drifts<GizmoMfm>(EnergyConversion::total, 3, 4e-3);
  for (int k = 1; k < 3; ++k) {
    EXPECT_GT(total[k] / total[k - 1], 0.15) << k;
    EXPECT_LT(total[k] / total[k - 1], 0.35) << k;
  }
  const auto old = collapse_drifts<GizmoMfm>(EnergyConversion::swift2019, 2, 4e-3);
  EXPECT_GT(old[1], 100 * std::abs(total[1]));
  EXPECT_GT(old[1] / old[0], 0.4);
  EXPECT_LT(old[1] / old[0], 0.6);
}

TYPED_TEST(GizmoRun, ConservativeExchangeConservesWithIndividualSteps) {
  using S = TypeParam;
  const auto ic = test::stirred_box(10, 60.0);
  Params params;
  params.conservative_flux_exchange = true;
  const ConservedTotals t0 = totals_of_ic(ic);
  const auto parts = run<S>(ic, test::config_for("gizmo_exchange", 0.02), params);
  std::map<int, int> bins;
  for (const auto& p : parts) ++bins[p.time_bin];
  const ConservedTotals t1 = totals_of<S>(parts);
  EXPECT_NEAR(t1.mass, t0.mass, 1e-14 * t0.mass);
  EXPECT_LT(norm(t1.momentum - t0.momentum), 1e-13 * t0.momentum_scale) << norm(t1.momentum - t0.momentum);
  EXPECT_LT(std::abs(t1.energy - t0.energy) / t0.energy, 5e-3);  // first order in dt
  std::cout << "[ info ] " << S::name << " exchange, " << bins.size() << " bins: momentum drift "
            << norm(t1.momentum - t0.momentum) / t0.momentum_scale << " energy " << (t1.energy - t0.energy) / t0.energy
            << "\n";
}

// The symmetric flux loop takes its pairs from the Verlet lists: a skin so thin that the lists
// keep being rebuilt and one that lasts the run give the same bits (see test_simulation.cpp).
TYPED_TEST(GizmoRun, NeighbourListScaleDoesNotChangeResults) {
  using S = TypeParam;
  const auto ic = test::stirred_box(8);
  auto thin = test::config_for("gizmo_thin_skin", 0.01);
  thin.list_scale = 1.16;
  auto thick = test::config_for("gizmo_thick_skin", 0.01);
  thick.list_scale = 2.0;
  const auto a = run<S>(ic, thin);
  const auto b = run<S>(ic, thick);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x.x, b[i].x.x) << "particle " << a[i].id;
    ASSERT_EQ(a[i].momentum.y, b[i].momentum.y) << "particle " << a[i].id;
    ASSERT_EQ(a[i].energy, b[i].energy) << "particle " << a[i].id;
  }
}

// ---- the lazy drift (docs/physics.md 2.5 "Drift", 3.7) ----------------------------------------------
// A cold rarefied lattice (spacing 1/16) around a hot blob twice as dense (spacing 1/32, r < 0.12):
// the blob's particles take short steps, the cold gas long ones, and a cold particle's support is
// twice a hot one's, so cold partners reach hot particles by their own H from beyond the hot
// particles' gather (what the symmetric flux loop's pairs need drifted).
InitialConditions hot_dense_blob() {
  const auto outer = test::lattice(16, 1.0, 1e-4, 0.05, 3), inner = test::lattice(32, 8.0, 10.0, 0.05, 5);
  const Vec3 centre{0.5, 0.5, 0.5};
  InitialConditions ic;
  ic.box = outer.box;
  auto take = [&](const InitialConditions& from, bool inside) {
    for (std::size_t i = 0; i < from.x.size(); ++i)
      if ((norm(from.x[i] - centre) < 0.12) == inside) {
        ic.x.push_back(from.x[i]), ic.v.push_back(from.v[i]), ic.m.push_back(from.m[i]);
        ic.h.push_back(from.h[i]), ic.u.push_back(from.u[i]), ic.id.push_back(ic.id.size() + 1);
      }
  };
  take(outer, false), take(inner, true);
  return ic;
}

// A particle with every rate the drift reads set, and gravity.
GizmoPart drifting_particle() {
  GizmoPart p;
  p.m = 1e-3, p.volume = 1e-3, p.rho = 1.0, p.P = 0.4, p.energy = 1e-3;
  p.h = 0.1, p.dh_dt = 0.01, p.dm_dt = 1e-4, p.dE_dt = -2e-4;
  p.dp_dt = {1e-4, 0, -2e-4};
  p.w = p.v = p.v_full = Vec3{0.1, -0.2, 0.3};
  p.a_grav = {0.5, -1.0, 2.0};
  return p;
}

// One drift over several steps with the last step's interval is the drifts of each step in turn
// (P from E over the last interval, SWIFT@2019): x, rho, w and v add up in dt, P is the last
// drift's, h's exp factor of dh/dt dt / h differs at second order (the eager drifts' h moves in
// between, as SPH's). The path-dependent options say so.
TYPED_TEST(GizmoRun, OneDriftOverSeveralStepsIsTheDriftsOfEachStep) {
  using S = TypeParam;
  const GizmoPart start = drifting_particle();
  const std::array<double, 3> steps = {0.004, 0.002, 0.001};
  GizmoPart eager = start, lazy = start;
  for (const double dt : steps) S::drift(eager, dt);
  S::drift(lazy, steps[0] + steps[1] + steps[2], steps[2]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(lazy.w[c], eager.w[c], 1e-15) << c;
    EXPECT_NEAR(lazy.v[c], eager.v[c], 1e-15) << c;
  }
  EXPECT_NEAR(lazy.rho, eager.rho, 1e-15);
  EXPECT_NEAR(lazy.P, eager.P, 1e-15 * eager.P);
  EXPECT_NEAR(lazy.h, eager.h, 1e-6 * eager.h);  // second order: (dh/dt)^2 dt_1 dt_2 / h
  EXPECT_NEAR(lazy.c, eager.c, 1e-14 * eager.c);
  GizmoPart same = start;
  S::drift(same, steps[0]);
  GizmoPart twice = start;
  S::drift(twice, steps[0], steps[0]);
  EXPECT_EQ(same.P, twice.P);  // drifting every step: the interval is the drift's own
  EXPECT_EQ(same.w.x, twice.w.x);

  Params params;
  EXPECT_TRUE(S::drift_is_additive(params));
  params.gravity_drift_2019 = true;
  EXPECT_EQ(S::drift_is_additive(params), !S::has_mass_flux);  // MFM ignores the option
  params.gravity_drift_2019 = false;
  params.conservative_flux_exchange = true;
  EXPECT_FALSE(S::drift_is_additive(params));
}

// The lazy drift drifts the leaves the active particles reach (their gather, and the stale
// partners whose own grown H reaches them: the symmetric flux loop's pairs) once over several
// steps; drifting every particle every step must give the same run: the same steps, updates and
// flux pairs (a partner left stale would be skipped: fewer pairs), the same states to rounding.
TYPED_TEST(GizmoRun, LazyDriftAgreesWithDriftingEveryStep) {
  using S = TypeParam;
  const auto ic = hot_dense_blob();
  struct Run {
    std::vector<GizmoPart> parts;
    RunSummary summary;
  };
  std::vector<Run> runs;
  for (bool lazy : {true, false}) {
    auto config = test::config_for("gizmo_lazy_drift", 0.03, 1.0);  // cold gas on long steps
    config.lazy_drift = lazy;
    Simulation<S, Wendland> sim(config, Params{}, ic, {});
    sim.initialise();
    if (lazy) {
      // The scene has what it is for: pairs of a particle on the smallest bin and one on a
      // longer bin beyond the first one's grown gather but within the second one's own H.
      int smallest = max_time_bin;
      for (const auto& p : sim.particles()) smallest = std::min<int>(smallest, p.time_bin);
      const double reach = NeighbourSearch<GizmoPart, Wendland>::search_margin * std::exp(1.1 * std::log(1.4) / 3);
      int reached_by_own_h = 0;
      for (const auto& pi : sim.particles())
        if (pi.time_bin == smallest)
          for (const auto& pj : sim.particles()) {
            const double r = norm(ic.box.nearest(pj.x - pi.x));
            reached_by_own_h +=
                pj.time_bin > smallest + 1 && r > reach * Wendland::gamma * pi.h && r < Wendland::gamma * pj.h;
          }
      EXPECT_GT(reached_by_own_h, 100);
    }
    while (!sim.finished()) sim.step();
    auto parts = sim.particles();
    std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    runs.push_back({std::move(parts), sim.summary()});
  }
  const auto &lazy_run = runs[0], &eager_run = runs[1];
  ASSERT_EQ(lazy_run.summary.steps, eager_run.summary.steps);
  ASSERT_EQ(lazy_run.summary.particle_updates, eager_run.summary.particle_updates);
  EXPECT_EQ(lazy_run.summary.force_pairs, eager_run.summary.force_pairs);
  // Few particles active per step on average: the scene exercises stale leaves.
  EXPECT_LT(lazy_run.summary.particle_updates, lazy_run.summary.steps * ic.x.size() / 4);
  double v_scale = 0;
  for (const auto& p : eager_run.parts) v_scale = std::max(v_scale, norm(p.v));
  ASSERT_GT(v_scale, 0.5) << "the blast must have moved the gas";
  double worst_v = 0, worst_rho = 0, worst_h = 0;
  for (std::size_t i = 0; i < eager_run.parts.size(); ++i) {
    const auto &lazy = lazy_run.parts[i], &eager = eager_run.parts[i];
    ASSERT_EQ(lazy.time_bin, eager.time_bin) << "particle " << lazy.id;
    ASSERT_LT(norm(ic.box.nearest(lazy.x - eager.x)), 1e-8) << "particle " << lazy.id;
    worst_v = std::max(worst_v, norm(lazy.v - eager.v) / v_scale);
    worst_rho = std::max(worst_rho, std::abs(lazy.rho - eager.rho) / eager.rho);
    worst_h = std::max(worst_h, std::abs(lazy.h - eager.h) / eager.h);
  }
  std::cout << "[ info ] " << S::name << " lazy/eager: " << lazy_run.summary.steps << " steps, updates "
            << lazy_run.summary.particle_updates << ", largest differences v " << worst_v << " rho " << worst_rho
            << " h " << worst_h << "\n";
  // Rounding only: the drifts group the same terms differently (measured at most 1e-12 of v, 4e-12
  // of rho, 1e-13 of h here, MFM and MFV), grown over 128 steps of fluxes. 1e-8 leaves room for
  // that growth, far below what a flux partner missed would do (its share of a particle's rates,
  // ~1e-2) or an h solve ending one iteration apart (SPH's 1e-5, test_simulation.cpp: not met here).
  EXPECT_LT(worst_v, 1e-8);
  EXPECT_LT(worst_rho, 1e-8);
  EXPECT_LT(worst_h, 1e-8);
}

TEST(GizmoMfmRun, MassesNeverChange) {
  const auto ic = test::stirred_box(10, 60.0);  // a hot spot: individual steps, shocks
  const auto parts = run<GizmoMfm>(ic, test::config_for("gizmo_mfm_mass", 0.02));
  std::set<int> bins;
  for (const auto& p : parts) {
    ASSERT_EQ(p.m, ic.m[p.id - 1]) << "particle " << p.id;
    bins.insert(p.time_bin);
  }
  EXPECT_GT(bins.size(), 1u);
}

TEST(GizmoMfvRun, MassFlowsAndStaysPositive) {
  const auto ic = test::stirred_box(10, 60.0);
  const auto parts = run<GizmoMfv>(ic, test::config_for("gizmo_mfv_mass", 0.02));
  double changed = 0;
  for (const auto& p : parts) {
    ASSERT_GT(p.m, 0.0);
    changed = std::max(changed, std::abs(p.m - ic.m[p.id - 1]) / ic.m[p.id - 1]);
  }
  EXPECT_GT(changed, 1e-4);
}

// The w_corr hook of Simulation::density_stage: a single layer of particles has a singular E, so
// w_corr is reduced 7 times (below 0.5: SPH fallback) and each reduction repeats the h solve with
// n multiplied by w_corr, which gives a larger h than the uncorrected (SPH) solve.
TEST(GizmoRun, IllConditionedLayerTakesMoreNeighbours) {
  InitialConditions ic;
  const int n = 24;  // fine enough that the grown support stays well inside half the box
  const double dx = 1.0 / n;
  ic.box.size = {1, 1, 1};
  ic.box.periodic = true;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      ic.x.push_back({(i + 0.5) * dx, (j + 0.5) * dx, 0.5});
      ic.v.push_back({});
      ic.m.push_back(dx * dx * dx);
      ic.h.push_back(1.2348 * dx);
      ic.u.push_back(1.0);
      ic.id.push_back(ic.id.size() + 1);
    }
  Simulation<PressureEnergy, Wendland> sph(
      test::config_for("gizmo_layer_sph", 1e-3),
      PressureEnergy::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))), ic, {});
  sph.initialise();
  Simulation<GizmoMfm, Wendland> gizmo(test::config_for("gizmo_layer", 1e-3), Params{}, ic, {});
  gizmo.initialise();
  const double h_sph = sph.particles()[0].h;
  for (const auto& p : gizmo.particles()) {
    EXPECT_TRUE(std::isinf(p.condition));
    // h^3 n(h) w_corr = eta^3 with w_corr = 0.9^7 and n ~ h^-1 in a layer: h grows by about 0.9^-3.5.
    EXPECT_GT(p.h / h_sph, 1.2) << p.h << " vs " << h_sph;
    EXPECT_LT(p.h / h_sph, 1.6) << p.h << " vs " << h_sph;
    EXPECT_EQ(p.w_corr, 1.0);  // reset by the kick that closed the initialisation
  }
}

// The rescue's vacuum state (docs/physics.md 2.5) is legal: the health checks count vacuum particles
// instead of failing on their zero mass and density, up to Health.max_vacuum_fraction (at least 8).
TEST(GizmoMfvRun, HealthChecksCountRescuedVacuumAndFailWhenTooMany) {
  const auto ic = test::lattice(8, 1.0, 1.0, 0.02, 5);
  auto make_vacuum = [](GizmoPart& p) {
    p.m = 0;
    p.energy = 0;
    p.momentum = {};
  };
  Simulation<GizmoMfv, Wendland> few(test::config_for("gizmo_vacuum_few", 0.01), Params{}, ic, {});
  few.initialise();
  for (int k = 0; k < 3; ++k) make_vacuum(few.particles()[100 + k]);
  while (!few.finished()) few.step();
  EXPECT_GE(few.summary().vacuum_particles, 3u);

  Simulation<GizmoMfv, Wendland> many(test::config_for("gizmo_vacuum_many", 0.01), Params{}, ic, {});
  many.initialise();
  for (int k = 0; k < 20; ++k) make_vacuum(many.particles()[100 + k]);
  try {
    while (!many.finished()) many.step();
    FAIL() << "20 of 512 particles in vacuum should fail the run";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("rescued to vacuum"), std::string::npos) << e.what();
  }
}

// Gizmo.gravity_drift (issue 21, item 6; docs/physics.md 2.5): with one drift per step the two
// forms agree; a particle drifted k times within its step gets k dt a_grav in its fluid velocity
// from "once" and dt a_grav k(k+1)/2 from SWIFT@2019's MFV form, which re-adds what earlier drifts
// added. Only w changes; MFM ignores the option.
TEST(GizmoDrift, GravityDriftOptionCountsEarlierIntervalsAgainForMfvOnly) {
  auto params_of = [](const std::string& value) {
    auto file = ParameterFile::from_string("Gizmo:\n  gravity_drift: " + value + "\n");
    return gizmo::read_params(file);
  };
  EXPECT_THROW(params_of("twice"), InputError);
  const auto once = params_of("once"), old = params_of("swift2019");
  EXPECT_FALSE(gizmo::Params{}.gravity_drift_2019);
  const GizmoPart start = drifting_particle();
  const double dt = 0.01;
  auto drifted = [&](const gizmo::Params& params, int k, auto scheme) {
    using S = decltype(scheme);
    GizmoPart p = start;
    S::prepare_force(p, params, 0.0);
    p.dm_dt = start.dm_dt, p.dp_dt = start.dp_dt, p.dE_dt = start.dE_dt, p.dh_dt = start.dh_dt;
    for (int i = 0; i < k; ++i) S::drift(p, dt);
    return p;
  };
  for (int k : {1, 3}) {
    const auto a = drifted(once, k, GizmoMfv{}), b = drifted(old, k, GizmoMfv{});
    const double fw = k * (k + 1) / 2.0;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(b.w[c] - a.w[c], (fw - k) * dt * start.a_grav[c], 1e-14) << "k = " << k;
      EXPECT_EQ(a.v[c], b.v[c]);
    }
    EXPECT_EQ(a.rho, b.rho);
    EXPECT_EQ(a.P, b.P);
    EXPECT_EQ(a.h, b.h);
    const auto m1 = drifted(once, k, GizmoMfm{}), m2 = drifted(old, k, GizmoMfm{});
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m1.w[c], m2.w[c]);
  }
}

// MFV's gravity work of the mass fluxes, -(dt/2) (sum_j F_m,ij x_ij) . a_grav, is part of the
// energy change that Gizmo.thermal_energy_floor bounds, as in Hopkins' GIZMO kick (dEnt_Gravity
// inside du_tot before "lose at most half"). Outside it, gas lifted through the one-sided faces of
// the cold collapse's surface paid from a thermal energy it barely had: E fell to 0 and the
// rescue emptied 24 particles at t = 0.088 (stress/README.md). Here the work is twice E: the kick
// leaves E/2 (floor on) and keeps the particle; without the floor E reaches 0 and it is vacuum.
// MFM has no mass flux and no such term.
TEST(GizmoKick, MfvGravityWorkOfTheMassFluxIsInsideTheEnergyFloor) {
  auto params_of = [](bool floor) {
    auto file =
        ParameterFile::from_string(std::string("Gizmo:\n  thermal_energy_floor: ") + (floor ? "true" : "false") + "\n");
    return gizmo::read_params(file);
  };
  const double dt = 0.01, E = 1e-6;
  auto kicked = [&](bool floor, auto scheme) {
    using S = decltype(scheme);
    GizmoPart p;
    p.m = 1e-3, p.volume = 1e-3, p.rho = 1.0, p.P = 2.0 / 3.0 * E / p.volume, p.energy = E;
    p.momentum = {0, 0, 1e-5};
    S::prepare_force(p, params_of(floor), 0.0);
    p.mass_flux_dx = {0, 0, -1.0};     // mass arriving from below: F_m x_ij points up
    p.a_grav = {0, 0, -4.0 * E / dt};  // work -(dt/2) (-1)(-4 E/dt) = -2 E
    S::kick(p, dt);
    return p;
  };
  const auto held = kicked(true, GizmoMfv{}), drained = kicked(false, GizmoMfv{});
  EXPECT_DOUBLE_EQ(held.energy, 0.5 * E);
  EXPECT_GT(held.m, 0.0);
  EXPECT_FALSE(GizmoMfv::is_vacuum(held));
  EXPECT_TRUE(GizmoMfv::is_vacuum(drained));
  EXPECT_EQ(kicked(false, GizmoMfm{}).energy, E);  // MFM: no work term, no fluxes here

  // The same work at every kick halves E each time; it stops at the smallest normal double
  // instead of underflowing to 0 (which would make the particle vacuum), as the cold collapse's
  // surface did at t = 0.42 after about 1000 halvings.
  GizmoPart p = held;
  for (int k = 0; k < 1200; ++k) {
    p.a_grav = {0, 0, -1e300};  // work far above any E
    GizmoMfv::kick(p, dt);
  }
  EXPECT_EQ(p.energy, std::numeric_limits<double>::min());
  EXPECT_EQ(p.m, held.m);
  EXPECT_FALSE(GizmoMfv::is_vacuum(p));
}

// Gizmo.energy_conversion: total (docs/physics.md 2.5). One kick changes E + |p|^2/2m by exactly
// its total-energy flux (with MFV's mass flux too), and a kick by -dt, the limiter's undo of a
// half-kick, restores the state.
template <class S>
void check_total_energy_kick() {
  GizmoPart p;
  p.m = 1e-3, p.volume = 1e-3, p.rho = 1.0, p.energy = 2e-3;
  p.momentum = {3e-3, -1e-3, 2e-3};
  p.w = p.v = p.v_full = p.momentum * (1.0 / p.m);
  p.dm_dt = S::has_mass_flux ? 2e-3 : 0.0;
  p.dp_dt = {4e-2, 1e-2, -3e-2};
  p.dE_dt = 5e-2;  // as the flux loop leaves it: converted with u = w (MFV) or v (MFM)
  p.energy_floor = true;
  p.energy_conversion = EnergyConversion::total;
  S::end_force(p);
  const double dEtot_dt = p.dE_dt + dot(p.w, p.dp_dt) - 0.5 * norm2(p.w) * p.dm_dt;
  EXPECT_DOUBLE_EQ(p.dEtot_dt, dEtot_dt);
  const GizmoPart start = p;
  auto total = [](const GizmoPart& q) { return q.energy + 0.5 * norm2(q.momentum) / q.m; };
  const double dt = 0.05;
  S::kick(p, dt);
  EXPECT_NEAR(total(p) - total(start), dEtot_dt * dt, 1e-15);
  EXPECT_DOUBLE_EQ(p.m, start.m + start.dm_dt * dt);
  S::kick(p, -dt);
  EXPECT_NEAR(p.energy, start.energy, 1e-17);
  EXPECT_NEAR(p.m, start.m, 1e-18);
  EXPECT_NEAR(norm(p.momentum - start.momentum), 0.0, 1e-18);
  // The old conversion adds the loop's thermal rate: |dp|^2/2m more than the total form here.
  p = start;
  p.energy_conversion = EnergyConversion::swift2019;
  S::kick(p, dt);
  EXPECT_DOUBLE_EQ(p.energy, start.energy + start.dE_dt * dt);
}
TEST(GizmoKick, TotalEnergyKickChangesTheTotalByTheFluxMfm) { check_total_energy_kick<GizmoMfm>(); }
TEST(GizmoKick, TotalEnergyKickChangesTheTotalByTheFluxMfv) { check_total_energy_kick<GizmoMfv>(); }

TEST(GizmoKick, EnergyConversionOptionIsReadAndChecked) {
  auto params_of = [](const std::string& value) {
    auto file = ParameterFile::from_string("Gizmo:\n  energy_conversion: " + value + "\n");
    return gizmo::read_params(file);
  };
  EXPECT_EQ(gizmo::Params{}.energy_conversion, EnergyConversion::total);
  EXPECT_EQ(params_of("total").energy_conversion, EnergyConversion::total);
  EXPECT_EQ(params_of("predicted").energy_conversion, EnergyConversion::predicted);
  EXPECT_EQ(params_of("swift2019").energy_conversion, EnergyConversion::swift2019);
  EXPECT_THROW(params_of("thermal"), InputError);
}
