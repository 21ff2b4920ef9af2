// SPH accelerations equal -grad P / rho on a known pressure field, per scheme and kernel.
#include "derivative_check.hpp"
#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/pressure_energy.hpp"

using namespace arena;

template <class Pair>
class SphDerivatives : public ::testing::Test {};
template <class S, class K>
struct Case {
  using Scheme = S;
  using Kernel = K;
};
using Cases = ::testing::Types<Case<DensityEnergy, kernels::CubicSpline>, Case<DensityEnergy, kernels::QuinticSpline>,
                               Case<DensityEnergy, kernels::WendlandC2>, Case<DensityEntropy, kernels::CubicSpline>,
                               Case<DensityEntropy, kernels::QuinticSpline>, Case<DensityEntropy, kernels::WendlandC2>,
                               Case<PressureEnergy, kernels::CubicSpline>, Case<PressureEnergy, kernels::QuinticSpline>,
                               Case<PressureEnergy, kernels::WendlandC2>, Case<AnarchyPu, kernels::CubicSpline>,
                               Case<AnarchyPu, kernels::QuinticSpline>, Case<AnarchyPu, kernels::WendlandC2>>;
TYPED_TEST_SUITE(SphDerivatives, Cases);

TYPED_TEST(SphDerivatives, AccelerationIsMinusPressureGradientOverDensity) {
  test::expect_pressure_gradient<typename TypeParam::Scheme, typename TypeParam::Kernel>();
}
