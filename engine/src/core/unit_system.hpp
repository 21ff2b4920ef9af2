#pragma once
// Units of a quantity (exponents of mass, length, time) and the internal unit system in cgs.
#include <cmath>

namespace arena {

// Exponents of mass, length and time (current and temperature are always 0 here).
struct UnitExponents {
  double mass = 0, length = 0, time = 0;
};

// The internal unit system in cgs (SWIFT's InternalUnitSystem section; docs/parameters.md). The
// engine's equations are unit-free, so this only labels the snapshots: their Units group and every
// dataset's conversion factor to cgs.
struct UnitSystem {
  double mass_in_cgs = 1, length_in_cgs = 1, time_in_cgs = 1, current_in_cgs = 1, temperature_in_cgs = 1;
  // prod(base^exponent), the factor from internal to cgs values of a quantity with these units.
  double cgs_factor(const UnitExponents& e) const {
    return std::pow(mass_in_cgs, e.mass) * std::pow(length_in_cgs, e.length) * std::pow(time_in_cgs, e.time);
  }
};

}  // namespace arena
