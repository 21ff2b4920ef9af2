#pragma once
// GIZMO-MFM, meshless finite mass (docs/physics.md 2.6; SWIFT "gizmo-mfm"): the face carries no mass,
// so m_i never changes; the flux is the middle-state flux of riemann_flux_mfm (PVRS p* with the
// HLLC contact speed S*). Particles move with the fluid (v = p/m after each kick).
#include <string_view>

#include "hydro/gizmo/gizmo_scheme.hpp"

namespace arena {
namespace gizmo {

struct MfmPolicy {
  static constexpr std::string_view name = "gizmo-mfm";
  static constexpr std::string_view description =
      "GIZMO meshless finite mass (Hopkins 2015), PVRS/HLLC middle-state flux";
  static constexpr bool mass_flux = false;
  static Flux flux(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f, const Params&) {
    return riemann_flux_mfm(L, R, n, v_f, hydro_gamma);
  }
};

}  // namespace gizmo

using GizmoMfm = gizmo::GizmoScheme<gizmo::MfmPolicy>;

}  // namespace arena
