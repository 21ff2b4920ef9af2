#include "diagnostics/run_summary.hpp"

#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace arena {

double peak_memory_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void write_run_summary(const std::string& path, const RunSummary& s) {
  // ordered_json keeps the keys in the documented order (docs/formats.md); a non-finite number
  // is written as null.
  nlohmann::ordered_json json;
  json["status"] = s.status;
  json["reason"] = s.reason;
  json["scheme"] = s.scheme;
  json["kernel"] = s.kernel;
  json["num_particles"] = s.num_particles;
  json["threads"] = s.threads;
  json["git_commit"] = s.git_commit;
  json["parameter_file"] = s.parameter_file;
  json["wall_seconds"] = s.wall_seconds;
  json["phases"] = nlohmann::ordered_json::object();
  for (const auto& [name, seconds] : s.phases) json["phases"][name] = seconds;
  json["steps"] = s.steps;
  json["particle_updates"] = s.particle_updates;
  json["pair_interactions"] = s.pair_interactions;
  json["density_pairs"] = s.density_pairs;
  json["force_pairs"] = s.force_pairs;
  json["tree_rebuilds"] = s.tree_rebuilds;
  json["list_builds"] = s.list_builds;
  json["h_iterations"] = s.h_iterations;
  json["vacuum_particles"] = s.vacuum_particles;
  json["peak_memory_mb"] = s.peak_memory_mb;
  json["time_end"] = s.time_end;
  json["time_reached"] = s.time_reached;
  json["snapshots"] = s.snapshots;
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary);
    // Invalid UTF-8 (e.g. in a reason quoting a file name) is replaced, not thrown on.
    file << json.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace arena
