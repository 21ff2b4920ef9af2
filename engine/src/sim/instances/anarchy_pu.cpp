#include "hydro/anarchy_pu.hpp"

#include "sim/run_typed.hpp"

namespace arena {
ARENA_INSTANTIATE_SCHEME(AnarchyPu)
}
