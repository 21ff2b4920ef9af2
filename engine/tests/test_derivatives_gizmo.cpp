// GIZMO's flux-based accelerations equal -grad P / rho on a known pressure field, per scheme and kernel.
#include "derivative_check.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"

using namespace arena;

template <class Pair>
class GizmoDerivatives : public ::testing::Test {};
template <class S, class K>
struct Case {
  using Scheme = S;
  using Kernel = K;
};
using Cases = ::testing::Types<Case<GizmoMfm, kernels::CubicSpline>, Case<GizmoMfm, kernels::QuinticSpline>,
                               Case<GizmoMfm, kernels::WendlandC2>, Case<GizmoMfv, kernels::CubicSpline>,
                               Case<GizmoMfv, kernels::QuinticSpline>, Case<GizmoMfv, kernels::WendlandC2>>;
TYPED_TEST_SUITE(GizmoDerivatives, Cases);

TYPED_TEST(GizmoDerivatives, AccelerationIsMinusPressureGradientOverDensity) {
  test::expect_pressure_gradient<typename TypeParam::Scheme, typename TypeParam::Kernel>();
}
