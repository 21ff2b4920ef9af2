#pragma once
// The output directory a run writes into, checked before anything is written: it can be created
// and written to, and it holds no earlier run's outputs unless `arena run --overwrite` asked to
// replace them (docs/formats.md "Output directory"). Two runs' snapshots in one directory would
// otherwise look like one run to the analysis.
#include <string>
#include <vector>

#include "sim/run_config.hpp"

namespace arena {

// The files of `config`'s run that exist now: snapshots <basename>_NNNN.hdf5 and the failure
// diagnostics, statistics.txt, run_summary.json (and their .tmp), the restart files.
std::vector<std::string> existing_run_outputs(const RunConfig& config);

// Creates output_dir; for a fresh run, refuses (InputError naming the parameter file and
// Snapshots.output_dir) an earlier run's outputs there, or with config.overwrite removes exactly
// those files. A continued run (--restart) keeps them.
void prepare_output_directory(const RunConfig& config);

}  // namespace arena
