// Whole-engine physics checks on small runs: equilibrium, conservation, time-bin hierarchy and
// neighbour-list independence, for every SPH scheme (issue 2 test list; thread counts:
// test_thread_count.cpp).
#include <gtest/gtest.h>

#include <map>

#include "hydro/density_sph.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim_helpers.hpp"

using namespace arena;
using Wendland = kernels::WendlandC2;

template <class S>
class SchemeTest : public ::testing::Test {};
using SphSchemes = ::testing::Types<DensityEnergy, DensityEntropy, PressureEnergy>;
TYPED_TEST_SUITE(SchemeTest, SphSchemes);

namespace {

// A whole run: the particles at the end sorted by id, and the run's summary.
template <class S>
std::pair<std::vector<typename S::Part>, RunSummary> run_summarised(const InitialConditions& ic, RunConfig config) {
  Simulation<S, Wendland> sim(config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))),
                              ic, {});
  sim.initialise();
  while (!sim.finished()) sim.step();
  auto parts = sim.particles();
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return {std::move(parts), sim.summary()};
}

template <class S>
std::vector<typename S::Part> run(const InitialConditions& ic, RunConfig config) {
  return run_summarised<S>(ic, config).first;
}

// The limiter tests' scene: an 8^3 lattice at u = 1 whose particle nearest the centre is 10^6
// times hotter.
InitialConditions lattice_with_hot_particle() {
  auto ic = test::lattice(8, 1.0, 1.0);
  std::size_t hot = 0;
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}) < norm2(ic.x[hot] - Vec3{0.5, 0.5, 0.5})) hot = i;
  ic.u[hot] = 1e6;
  return ic;
}

}  // namespace

TYPED_TEST(SchemeTest, UniformLatticeStaysAtRest) {
  using S = TypeParam;
  const auto parts = run<S>(test::lattice(8, 2.0, 0.75), test::config_for("rest", 0.2));
  for (const auto& p : parts) {
    ASSERT_LT(norm(p.v), 1e-10) << "particle " << p.id;
    ASSERT_NEAR(S::internal_energy(p), 0.75, 1e-10);
  }
}

TYPED_TEST(SchemeTest, GlobalStepConservesMomentumAndEnergy) {
  using S = TypeParam;
  const auto ic = test::stirred_box(10);
  auto config = test::config_for("conserve", 0.1);
  config.global_timestep = true;
  Simulation<S, Wendland> sim(config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))),
                              ic, {});
  sim.initialise();
  double e0;
  Vec3 p0;
  test::totals<S>(sim.particles(), e0, p0);
  int steps = 0;
  while (!sim.finished()) {
    sim.step();
    ++steps;
  }
  double e1;
  Vec3 p1;
  test::totals<S>(sim.particles(), e1, p1);
  EXPECT_GT(steps, 10);
  EXPECT_LT(std::abs(e1 - e0) / e0, 1e-4) << "energy " << e0 << " -> " << e1;
  double momentum_scale = 0;
  for (const auto& p : sim.particles()) momentum_scale += p.m * norm(p.v);
  EXPECT_LT(norm(p1 - p0), 1e-13 * momentum_scale) << "momentum drift " << norm(p1 - p0);
}

TYPED_TEST(SchemeTest, TimeBinHierarchyAgreesWithGlobalStep) {
  using S = TypeParam;
  const auto ic = test::stirred_box(10);
  auto global = test::config_for("global", 0.05);
  global.global_timestep = true;
  const auto reference = run<S>(ic, global);
  const auto hierarchy = run<S>(ic, test::config_for("hierarchy", 0.05));
  double difference = 0, scale = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    difference += norm(reference[i].v - hierarchy[i].v);
    scale += norm(reference[i].v);
  }
  EXPECT_LT(difference / scale, 0.02);
}

// The Verlet lists are a cache of the tree walk: any list scale, from a skin so thin that the
// density loop keeps falling back to the tree to one that lasts the whole run, must give the
// same bits. A list missing a partner would change the sums.
TYPED_TEST(SchemeTest, NeighbourListScaleDoesNotChangeResults) {
  using S = TypeParam;
  const auto ic = test::stirred_box(10);
  std::vector<std::vector<typename S::Part>> runs;
  std::vector<std::uint64_t> builds;
  for (double scale : {1.16, 1.25, 2.0}) {
    auto config = test::config_for("list_scale", 0.05);
    config.list_scale = scale;
    Simulation<S, Wendland> sim(
        config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))), ic, {});
    sim.initialise();
    while (!sim.finished()) sim.step();
    builds.push_back(sim.summary().list_builds);
    runs.push_back(sim.particles());
  }
  EXPECT_GT(builds[0], builds[2]) << "the thin skin must force more list builds";
  for (std::size_t k = 1; k < runs.size(); ++k)
    for (std::size_t i = 0; i < runs[0].size(); ++i) {
      ASSERT_EQ(runs[0][i].x.x, runs[k][i].x.x) << "particle " << runs[0][i].id;
      ASSERT_EQ(runs[0][i].v.y, runs[k][i].v.y) << "particle " << runs[0][i].id;
      ASSERT_EQ(runs[0][i].rho, runs[k][i].rho) << "particle " << runs[0][i].id;
    }
}

// A uniform flow carries particles across the periodic faces many times: pairs across the faces
// (particles wrapped, tree coordinates not) must feel no force.
TYPED_TEST(SchemeTest, UniformFlowAcrossPeriodicFacesStaysUniform) {
  using S = TypeParam;
  auto ic = test::lattice(8, 2.0, 0.75, 0.0);
  const Vec3 flow{0.9, -0.6, 0.3};
  for (auto& v : ic.v) v = flow;
  const auto parts = run<S>(ic, test::config_for("uniform_flow", 2.5));
  for (const auto& p : parts) {
    ASSERT_LT(norm(p.v - flow), 1e-10) << "particle " << p.id;
    ASSERT_NEAR(S::internal_energy(p), 0.75, 1e-10);
    ASSERT_TRUE(ic.box.inside(p.x)) << "particle " << p.id << " left the box";
  }
  // Each particle moved 2.7 box lengths in x: its final place is the lattice shifted by the flow.
  for (const auto& p : parts) {
    Vec3 expected = ic.x[p.id - 1] + 2.5 * flow;
    ic.box.wrap(expected);
    ASSERT_LT(norm(ic.box.nearest(p.x - expected)), 1e-9) << "particle " << p.id;
  }
}

// The limiter's wake-up at t = 0 (docs/physics.md 3.5; issue 21, item 4): every bin is 0 in the
// first force loop, so the neighbour bins it records say nothing. A particle 10^6 times hotter
// than the gas around it makes its partners take its short step (their v_sig holds its sound
// speed), and the next ring out keeps the cold gas's long one. Before the first step the
// particles on the shortest steps (the hot one and its partners: the smallest bin and the one
// above) must have no gather neighbour (r < H_i) more than two bins above them. (The woken ring
// wakes its own neighbours when it next starts a step, as in SWIFT: the rule is per marker.)
// Without the limiter the contrast must be larger, or the test would prove nothing.
TYPED_TEST(SchemeTest, LimiterWakesNeighboursOfAHotParticleAtTimeZero) {
  using S = TypeParam;
  const auto ic = lattice_with_hot_particle();
  auto largest_contrast = [&](bool limiter) {
    auto config = test::config_for("limiter_t0", 0.1);
    config.timestep_limiter = limiter;
    Simulation<S, Wendland> sim(
        config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))), ic, {});
    sim.initialise();
    int largest = 0, smallest_bin = max_time_bin;
    for (const auto& p : sim.particles()) {
      EXPECT_GT(p.time_bin, 0) << "particle " << p.id << " has no step after the t = 0 evaluation";
      smallest_bin = std::min<int>(smallest_bin, p.time_bin);
    }
    for (const auto& pi : sim.particles()) {
      if (pi.time_bin > smallest_bin + 1) continue;
      for (const auto& pj : sim.particles())
        if (norm(ic.box.nearest(pj.x - pi.x)) < Wendland::gamma * pi.h)
          largest = std::max(largest, pj.time_bin - pi.time_bin);
    }
    return largest;
  };
  EXPECT_LE(largest_contrast(true), 2);
  EXPECT_GT(largest_contrast(false), 4) << "the IC must need the limiter";
}

// Lazy drift (docs/physics.md 3.7) drifts only the leaves the active particles reach, once over
// several steps where the eager drift goes step by step: the answers must agree to rounding, with
// the same steps. A blast in a cold jittered lattice keeps most particles inactive, and its front
// sweeps into leaves that were stale for many steps (what a missed partner would show).
TYPED_TEST(SchemeTest, LazyDriftAgreesWithDriftingEveryStep) {
  using S = TypeParam;
  auto ic = test::lattice(16, 1.0, 1e-4, 0.05, 3);
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (norm(ic.x[i] - Vec3{0.5, 0.5, 0.5}) < 0.1) ic.u[i] = 10.0;
  std::vector<std::vector<typename S::Part>> runs;
  std::vector<std::uint64_t> steps, updates;
  for (bool lazy : {true, false}) {
    auto config = test::config_for("lazy_drift", 0.05, 1.0);  // cold gas on long steps
    config.lazy_drift = lazy;
    auto [parts, summary] = run_summarised<S>(ic, config);
    steps.push_back(summary.steps);
    updates.push_back(summary.particle_updates);
    runs.push_back(std::move(parts));
  }
  ASSERT_EQ(steps[0], steps[1]);
  ASSERT_EQ(updates[0], updates[1]);
  // Few particles active per step on average: the scene exercises stale leaves.
  EXPECT_LT(updates[0], steps[0] * runs[0].size() / 4);
  double v_scale = 0;
  for (const auto& p : runs[1]) v_scale = std::max(v_scale, norm(p.v));
  ASSERT_GT(v_scale, 0.5) << "the blast must have moved the gas";
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    const auto &lazy = runs[0][i], &eager = runs[1][i];
    // h is solved to SPH.h_tolerance (1e-4): a start differing in rounding can end its iteration
    // one step earlier or later (PU: h 1.6e-7 apart at most here), and the forces follow h, so
    // h, rho and v get 1e-5 (a partner missed inside its kernel would move them by its share).
    ASSERT_LT(norm(ic.box.nearest(lazy.x - eager.x)), 1e-8) << "particle " << lazy.id;
    ASSERT_LT(norm(lazy.v - eager.v), 1e-5 * v_scale) << "particle " << lazy.id;
    ASSERT_NEAR(lazy.rho, eager.rho, 1e-5 * eager.rho) << "particle " << lazy.id;
    ASSERT_NEAR(lazy.h, eager.h, 1e-5 * eager.h) << "particle " << lazy.id;
  }
}

// The stepper keeps every particle's bin beside the particles (Stepper::bins(), what the limiter's
// search reads): it must equal each particle's own time_bin after the t = 0 evaluation and after
// every step, across tree rebuilds (a new particle order) and the limiter's wake-ups (bins lowered
// mid-step, outside the active set). The blast of LazyDriftAgreesWithDriftingEveryStep has both.
TYPED_TEST(SchemeTest, StepperBinsAgreeWithTheParticlesAfterEveryStep) {
  using S = TypeParam;
  auto ic = test::lattice(16, 1.0, 1e-4, 0.05, 3);
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (norm(ic.x[i] - Vec3{0.5, 0.5, 0.5}) < 0.1) ic.u[i] = 10.0;
  auto config = test::config_for("stepper_bins", 0.05, 1.0);  // long enough to rebuild the tree
  Simulation<S, Wendland> sim(config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))),
                              ic, {});
  auto expect_bins_agree = [&] {
    const auto& parts = sim.particles();
    const auto& bins = sim.stepper().bins();
    ASSERT_EQ(bins.size(), parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i)
      ASSERT_EQ(bins[i], parts[i].time_bin) << "particle " << parts[i].id << " after step " << sim.summary().steps;
  };
  sim.initialise();
  expect_bins_agree();
  std::uint64_t woken = 0;  // particles whose bin dropped while their step was not ending
  std::map<std::uint64_t, std::pair<TimeBin, IntegerTime>> before;
  while (!sim.finished()) {
    for (const auto& p : sim.particles()) before[p.id] = {p.time_bin, end_of_step(p)};
    sim.step();
    expect_bins_agree();
    for (const auto& p : sim.particles())
      woken += p.time_bin < before[p.id].first && before[p.id].second != sim.stepper().now();
  }
  EXPECT_GT(woken, 0u) << "the scene must wake particles mid-step";
  EXPECT_GT(sim.summary().tree_rebuilds, 1u) << "the scene must rebuild the tree";
}

// TimeIntegration.limiter_rule: vsig_ratio (SWIFT@2019; docs/physics.md 3.5; issue 21, item 6).
// Around the hot particle every gather neighbour whose v_sig is 4.1 times below a marker's must be
// put on the smallest bin starting now; the default two-bin rule leaves some of them higher. On
// a smooth flow, where neither rule has anything to do, the two give the same bits.
TYPED_TEST(SchemeTest, VsigRatioLimiterWakesSlowNeighboursOntoTheSmallestBin) {
  using S = TypeParam;
  const auto ic = lattice_with_hot_particle();
  auto params = [] { return S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))); };
  auto slow_neighbours_above_smallest = [&](bool vsig_ratio) {
    auto config = test::config_for("limiter_vsig", 0.1);
    config.limiter_vsig_ratio = vsig_ratio;
    Simulation<S, Wendland> sim(config, params(), ic, {});
    sim.initialise();
    int smallest = max_time_bin, marked = 0, above = 0;
    for (const auto& p : sim.particles()) smallest = std::min<int>(smallest, p.time_bin);
    for (const auto& pj : sim.particles()) {
      bool is_marked = false;
      for (const auto& pi : sim.particles())
        is_marked = is_marked || (&pi != &pj && norm(ic.box.nearest(pj.x - pi.x)) < Wendland::gamma * pi.h &&
                                  pi.v_sig > 4.1 * pj.v_sig);
      marked += is_marked;
      above += is_marked && pj.time_bin > smallest;
    }
    EXPECT_GT(marked, 10);
    return above;
  };
  EXPECT_EQ(slow_neighbours_above_smallest(true), 0);
  EXPECT_GT(slow_neighbours_above_smallest(false), 0);

  const auto smooth = test::stirred_box(8, 1.2);
  auto run_with = [&](bool vsig_ratio) {
    auto config = test::config_for("limiter_vsig_smooth", 0.02);
    config.limiter_vsig_ratio = vsig_ratio;
    Simulation<S, Wendland> sim(config, params(), smooth, {});
    sim.initialise();
    while (!sim.finished()) sim.step();
    auto parts = sim.particles();
    std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    return parts;
  };
  const auto bins = run_with(false), ratio = run_with(true);
  for (std::size_t i = 0; i < bins.size(); ++i) {
    ASSERT_EQ(bins[i].x.x, ratio[i].x.x) << "particle " << bins[i].id;
    ASSERT_EQ(bins[i].v.y, ratio[i].v.y) << "particle " << bins[i].id;
  }
}
