// SPH accelerations equal -grad P / rho on a known pressure field, per scheme and kernel.
#include "derivative_check.hpp"
#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/pressure_energy.hpp"

using namespace arena;

template <class Pair>
class SphDerivatives : public ::testing::Test {};
using Cases =
    ::testing::Types<test::Case<DensityEnergy, kernels::CubicSpline>, test::Case<DensityEnergy, kernels::QuinticSpline>,
                     test::Case<DensityEnergy, kernels::WendlandC2>, test::Case<DensityEntropy, kernels::CubicSpline>,
                     test::Case<DensityEntropy, kernels::QuinticSpline>,
                     test::Case<DensityEntropy, kernels::WendlandC2>, test::Case<PressureEnergy, kernels::CubicSpline>,
                     test::Case<PressureEnergy, kernels::QuinticSpline>,
                     test::Case<PressureEnergy, kernels::WendlandC2>, test::Case<AnarchyPu, kernels::CubicSpline>,
                     test::Case<AnarchyPu, kernels::QuinticSpline>, test::Case<AnarchyPu, kernels::WendlandC2>>;
TYPED_TEST_SUITE(SphDerivatives, Cases);

TYPED_TEST(SphDerivatives, AccelerationIsMinusPressureGradientOverDensity) {
  test::expect_pressure_gradient<typename TypeParam::Scheme, typename TypeParam::Kernel>();
}
