// GIZMO's flux-based accelerations equal -grad P / rho on a known pressure field, per scheme and kernel.
#include "derivative_check.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"

using namespace arena;

template <class Pair>
class GizmoDerivatives : public ::testing::Test {};
using Cases = ::testing::Types<test::Case<GizmoMfm, kernels::CubicSpline>, test::Case<GizmoMfm, kernels::QuinticSpline>,
                               test::Case<GizmoMfm, kernels::WendlandC2>, test::Case<GizmoMfv, kernels::CubicSpline>,
                               test::Case<GizmoMfv, kernels::QuinticSpline>, test::Case<GizmoMfv, kernels::WendlandC2>>;
TYPED_TEST_SUITE(GizmoDerivatives, Cases);

TYPED_TEST(GizmoDerivatives, AccelerationIsMinusPressureGradientOverDensity) {
  test::expect_pressure_gradient<typename TypeParam::Scheme, typename TypeParam::Kernel>();
}
