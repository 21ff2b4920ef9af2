// Kernels: normalisation, derivatives against finite differences, neighbour numbers (docs/physics.md 1.3-1.4).
#include <gtest/gtest.h>

#include <numbers>

#include "kernels/kernels.hpp"

using namespace arena;
using namespace arena::kernels;

template <class K>
class KernelTest : public ::testing::Test {};
using AllKernels = ::testing::Types<CubicSpline, QuinticSpline, WendlandC2>;
TYPED_TEST_SUITE(KernelTest, AllKernels);

TYPED_TEST(KernelTest, IntegratesToOne) {
  using K = TypeParam;
  const double h = 0.7;
  const int steps = 200000;
  const double H = K::gamma * h, dr = H / steps;
  double integral = 0;
  for (int k = 0; k < steps; ++k) {
    const double r = (k + 0.5) * dr;
    integral += 4.0 * std::numbers::pi * r * r * evaluate<K>(r, 1.0 / h).w * dr;
  }
  EXPECT_NEAR(integral, 1.0, 1e-6);
}

TYPED_TEST(KernelTest, DerivativesMatchFiniteDifferences) {
  using K = TypeParam;
  const double h = 1.3, eps = 1e-6;
  for (double q = 0.02; q < 0.99; q += 0.037) {
    const double r = q * K::gamma * h;
    const auto W = evaluate<K>(r, 1.0 / h);
    const double dr_fd = (evaluate<K>(r + eps, 1.0 / h).w - evaluate<K>(r - eps, 1.0 / h).w) / (2 * eps);
    const double dh_fd = (evaluate<K>(r, 1.0 / (h + eps)).w - evaluate<K>(r, 1.0 / (h - eps)).w) / (2 * eps);
    EXPECT_NEAR(W.dw_dr, dr_fd, 1e-6 * (1 + std::abs(dr_fd))) << "q = " << q;
    EXPECT_NEAR(W.dw_dh, dh_fd, 1e-6 * (1 + std::abs(dh_fd))) << "q = " << q;
    EXPECT_LE(W.dw_dr, 0.0);
  }
}

TYPED_TEST(KernelTest, CompactSupportAndSelfValue) {
  using K = TypeParam;
  EXPECT_EQ(evaluate<K>(K::gamma * (1.0 + 1e-12), 1.0).w, 0.0);
  EXPECT_EQ(evaluate<K>(K::gamma * 1.01, 1.0).w, 0.0);
  EXPECT_NEAR(evaluate<K>(0.0, 1.0).w, self_value<K>(1.0), 1e-14);
}

TEST(Kernels, StandardDeviationIsHalfTheSmoothingLength) {
  // h is twice the per-axis standard deviation: integral of x^2 W = (h/2)^2.
  auto second_moment = [](auto kernel_tag) {
    using K = decltype(kernel_tag);
    const double h = 1.0;
    const int steps = 100000;
    const double dr = K::gamma * h / steps;
    double moment = 0;
    for (int k = 0; k < steps; ++k) {
      const double r = (k + 0.5) * dr;
      moment += 4.0 * std::numbers::pi * r * r * (r * r / 3.0) * evaluate<K>(r, 1.0 / h).w * dr;
    }
    return moment;
  };
  EXPECT_NEAR(second_moment(CubicSpline{}), 0.25, 1e-6);
  EXPECT_NEAR(second_moment(QuinticSpline{}), 0.25, 1e-6);
  EXPECT_NEAR(second_moment(WendlandC2{}), 0.25, 1e-6);
}

TEST(Kernels, NeighbourNumbersOfPhysicsTable) {
  EXPECT_NEAR(neighbour_number<CubicSpline>(1.2348), 48.00, 0.01);
  EXPECT_NEAR(neighbour_number<QuinticSpline>(1.2348), 83.49, 0.01);
  EXPECT_NEAR(neighbour_number<WendlandC2>(1.2348), 57.27, 0.01);
  EXPECT_NEAR(neighbour_number<CubicSpline>(1.238), 48.37, 0.01);
}
