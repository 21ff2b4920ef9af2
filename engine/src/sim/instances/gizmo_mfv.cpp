#include "hydro/gizmo/gizmo_mfv.hpp"

#include "sim/run_typed.hpp"

namespace arena {
ARENA_INSTANTIATE_SCHEME(GizmoMfv)
}
