#pragma once
// GIZMO-MFV, meshless finite volume (docs/physics.md 2.7; SWIFT "gizmo-mfv"): the face moves with the
// kernel-weighted mean particle velocity and mass crosses it; the flux is the full HLLC flux of
// riemann_flux_mfv (Toro eq. 10.39, or SWIFT@2019's variant with Gizmo.hllc_variant: swift2019).
#include <string_view>

#include "hydro/gizmo/gizmo_scheme.hpp"

namespace arena {
namespace gizmo {

struct MfvPolicy {
  static constexpr std::string_view name = "gizmo-mfv";
  static constexpr std::string_view description = "GIZMO meshless finite volume (Hopkins 2015), HLLC flux";
  static constexpr bool mass_flux = true;
  static Flux flux(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f, const Params& params) {
    return riemann_flux_mfv(L, R, n, v_f, hydro_gamma, params.hllc_variant);
  }
};

}  // namespace gizmo

using GizmoMfv = gizmo::GizmoScheme<gizmo::MfvPolicy>;

}  // namespace arena
