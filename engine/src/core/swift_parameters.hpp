#pragma once
// SWIFT's parameter files run here unchanged (docs/parameters.md, "SWIFT parameter files"). SWIFT's
// spellings of settings this engine has are rewritten into its own; SWIFT's keys with no meaning
// here (its scheduler, subgrid physics, cosmology, ...) are dropped and named in one warning line;
// a key that neither code knows is left for ParameterFile::check_unknown to reject.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "core/unit_system.hpp"

namespace arena {

class ParameterFile;

namespace swift {

// Rewrites `root` in place; `origin` names the file in messages and `directory` resolves the
// output-list file. Logs the one warning line and returns the dropped keys ("Section:key", or
// "Section" for a whole section). Throws InputError for a SWIFT setting this engine cannot honour
// (e.g. SPH:minimal_temperature > 0) or a broken output list.
std::vector<std::string> translate(YAML::Node& root, const std::string& origin, const std::string& directory);

// SWIFT's `-P Section:key:value` as this engine's `--set Section:key=value`. Throws InputError.
std::string set_from_swift_override(const std::string& assignment);

}  // namespace swift

// The InternalUnitSystem section (SWIFT's keys: UnitMass_in_cgs, UnitLength_in_cgs,
// UnitVelocity_in_cgs, UnitCurrent_in_cgs, UnitTemp_in_cgs; all 1 by default).
UnitSystem read_unit_system(ParameterFile& file);

}  // namespace arena
