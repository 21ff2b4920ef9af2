#include "hydro/gizmo/gizmo_mfm.hpp"

#include "sim/run_typed.hpp"

namespace arena {
ARENA_INSTANTIATE_SCHEME(GizmoMfm)
}
