#pragma once
// run_summary.json: what the study's runtime axis and the report read about a run.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace arena {

struct RunSummary {
  std::string status = "ok";  // "ok" or "failed"
  std::string reason;
  std::string scheme, kernel, git_commit, parameter_file;
  std::uint64_t num_particles = 0;
  int threads = 1;
  double wall_seconds = 0;
  std::map<std::string, double> phases;  // seconds per phase
  std::uint64_t steps = 0, particle_updates = 0, pair_interactions = 0;
  std::uint64_t density_pairs = 0, force_pairs = 0, tree_rebuilds = 0, list_builds = 0, h_iterations = 0;
  std::uint64_t vacuum_particles = 0;  // GIZMO: most particles seen at once in the rescue's vacuum state
  double peak_memory_mb = 0;
  double time_end = 0, time_reached = 0;
  std::vector<std::string> snapshots;
};

// Peak resident memory of this process in MiB.
double peak_memory_mb();
// Writes atomically (temporary name, then rename).
void write_run_summary(const std::string& path, const RunSummary& summary);

}  // namespace arena
