#include "hydro/pressure_energy.hpp"

#include "sim/run_typed.hpp"

namespace arena {
ARENA_INSTANTIATE_SCHEME(PressureEnergy)
}
