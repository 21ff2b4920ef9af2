// The smoothing-length solve reaches h^3 n(h) = eta^3 for every particle of a glass-like set,
// from a poor initial guess, with every kernel (docs/physics.md 1.4).
#include <gtest/gtest.h>

#include <random>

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

namespace {
// The neighbours of a point at the centre of a jittered lattice (spacing 1), gathered to radius R.
NeighbourList lattice_neighbours(double R, unsigned seed) {
  NeighbourList list;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  const int n = static_cast<int>(R) + 1;
  std::uint32_t j = 0;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const Vec3 dx{a + jitter(rng), b + jitter(rng), c + jitter(rng)};
        if (norm(dx) >= R) continue;
        list.push(j++, dx, norm(dx));
      }
  return list;
}
}  // namespace

// docs/physics.md 1.4 step 7: when the iteration jumps to h_max, h_max is accepted with the
// densities of the h just evaluated (SWIFT's runner_do_ghost), not recomputed there: n, dn/dh and
// the entries' kernel values all belong to density_h < h_max.
TEST(HSolver, JumpToHMaxKeepsTheLastDensities) {
  using K = kernels::WendlandC2;
  auto list = lattice_neighbours(8.0, 3);
  HSolverParams params;
  params.h_max = 0.5;  // far below the answer (about 1.2): the first step from 0.3 reaches it
  const auto result = solve_smoothing_length<K>(0.3, list, params, [](double) {});
  ASSERT_TRUE(result.converged);
  EXPECT_EQ(result.h, params.h_max);
  EXPECT_TRUE(result.at_h_max);
  ASSERT_DOUBLE_EQ(result.density_h, 0.3) << "the densities of the h evaluated before the jump";
  double n, dn_dh, neighbours;
  auto copy = list;
  number_density<K>(copy, result.density_h, n, dn_dh, neighbours);
  EXPECT_DOUBLE_EQ(result.n, n);
  EXPECT_DOUBLE_EQ(result.dn_dh, dn_dh);
  for (std::size_t k = 0; k < list.size(); ++k) EXPECT_EQ(list.w()[k], copy.w()[k]);
}

// docs/physics.md 1.5: the grad-h guard fires for h > 0.9999 h_max, not only on a capped h.
TEST(HSolver, GradHGuardFiresNearHMax) {
  using K = kernels::CubicSpline;
  auto list = lattice_neighbours(8.0, 5);
  HSolverParams free;
  const auto solved = solve_smoothing_length<K>(1.0, list, free, [](double) {});
  ASSERT_TRUE(solved.converged);
  EXPECT_FALSE(solved.at_h_max) << "no h_max";
  HSolverParams near = free;
  near.h_max = solved.h * (1 + 5e-5);
  const auto capped = solve_smoothing_length<K>(solved.h, list, near, [](double) {});
  EXPECT_TRUE(capped.at_h_max);
  EXPECT_LE(capped.h, near.h_max);
  HSolverParams far = free;
  far.h_max = solved.h * 1.01;
  EXPECT_FALSE(solve_smoothing_length<K>(solved.h, list, far, [](double) {}).at_h_max);
}
