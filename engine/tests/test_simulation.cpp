// Whole-engine physics checks on small runs: equilibrium, conservation, time-bin hierarchy and
// thread-count independence, for every SPH scheme (issue 2 test list).
#include <gtest/gtest.h>
#include <omp.h>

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

template <class S>
std::vector<typename S::Part> run(const InitialConditions& ic, RunConfig config) {
  Simulation<S, Wendland> sim(config, S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string(""))),
                              ic, {});
  sim.initialise();
  while (!sim.finished()) sim.step();
  auto parts = sim.particles();
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return parts;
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

TYPED_TEST(SchemeTest, ThreadCountDoesNotChangeResults) {
  using S = TypeParam;
  const auto ic = test::stirred_box(10);
  omp_set_num_threads(1);
  const auto one = run<S>(ic, test::config_for("one_thread", 0.02));
  omp_set_num_threads(2);
  const auto two = run<S>(ic, test::config_for("two_threads", 0.02));
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].x.x, two[i].x.x);
    ASSERT_EQ(one[i].v.y, two[i].v.y);
    ASSERT_EQ(one[i].rho, two[i].rho);
  }
}
