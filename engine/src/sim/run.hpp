#pragma once
// Choose once at the top, template below: maps Scheme.name and Scheme.kernel onto one of the
// compiled Simulation<Scheme, Kernel> instantiations and runs it.
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "sim/run_config.hpp"

namespace arena {

struct SchemeEntry {
  std::string name, description;
};
std::vector<SchemeEntry> known_schemes();
std::vector<std::string> known_kernels();

// Reads the scheme's parameters, rejects unknown keys, reads the ICs (or the restart file of
// config.resume_from) and runs. Throws InputError (nothing written), NumericalError (diagnostics
// written) or Interrupted (restart file written).
void run_simulation(ParameterFile& file, const RunConfig& config);

// One instantiation; defined in sim/run_typed.hpp, instantiated per scheme in sim/instances/.
template <class S, class K>
void run_typed(ParameterFile& file, const RunConfig& config);

}  // namespace arena
