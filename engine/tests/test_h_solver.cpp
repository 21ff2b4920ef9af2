// The smoothing-length solve reaches h^3 n(h) = eta^3 for every particle of a glass-like set,
// from a poor initial guess, with every kernel (docs/physics.md 1.4).
#include <gtest/gtest.h>

#include "hydro/density_sph.hpp"
#include "sim_helpers.hpp"

using namespace arena;

template <class K>
class HSolverTest : public ::testing::Test {};
using AllKernels = ::testing::Types<kernels::CubicSpline, kernels::QuinticSpline, kernels::WendlandC2>;
TYPED_TEST_SUITE(HSolverTest, AllKernels);

TYPED_TEST(HSolverTest, ReachesTargetNeighbourNumberOnJitteredLattice) {
  using K = TypeParam;
  auto ic = test::lattice(12, 1.0, 1.0, 0.3, 7);
  for (auto& h : ic.h) h *= 0.4;  // far from the answer: the iteration must find it
  auto config = test::config_for("hsolve", 1.0);
  Simulation<DensityEnergy, K> sim(config, {}, ic, {});
  sim.initialise();
  const double eta3 = std::pow(config.h_solver.eta, 3);
  const double dx = 1.0 / 12;
  for (const auto& p : sim.particles()) {
    // Recompute n(h) by brute force at the solved h.
    double n = kernels::self_value<K>(1.0 / p.h);
    for (const auto& q : sim.particles()) {
      if (&q == &p) continue;
      n += kernels::evaluate<K>(norm(ic.box.nearest(p.x - q.x)), 1.0 / p.h).w;
    }
    ASSERT_NEAR(p.h * p.h * p.h * n / eta3, 1.0, 5e-4) << "particle " << p.id;
    ASSERT_GT(p.h, 0.8 * 1.2348 * dx);
    ASSERT_LT(p.h, 1.25 * 1.2348 * dx);
    // Density from the sum matches the number density times the (equal) mass.
    ASSERT_NEAR(p.rho, n * p.m, 1e-9 * p.rho);
  }
}

TEST(HSolver, LatticeGivesEtaTimesSpacing) {
  auto ic = test::lattice(10);
  Simulation<DensityEnergy, kernels::CubicSpline> sim(test::config_for("hlattice", 1.0), {}, ic, {});
  sim.initialise();
  // On a perfect lattice h = eta dx only approximately (the kernel sum is not the integral),
  // but every particle is equivalent: the spread must be at round-off.
  double h_min = 1e9, h_max = 0;
  for (const auto& p : sim.particles()) h_min = std::min(h_min, p.h), h_max = std::max(h_max, p.h);
  EXPECT_NEAR(h_min / h_max, 1.0, 1e-10);
  EXPECT_NEAR(h_max / (1.2348 / 10), 1.0, 0.02);
}
