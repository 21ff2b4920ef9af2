#include "hydro/density_sph.hpp"
#include "sim/run_typed.hpp"

namespace arena {
ARENA_INSTANTIATE_SCHEME(DensityEnergy)
}
