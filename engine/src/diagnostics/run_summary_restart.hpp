#pragma once
// The counters of run_summary.json across a restart: the continued run's summary counts the
// whole run. (Its identity fields, scheme to parameter file, are set again by the constructor.)
#include "diagnostics/run_summary.hpp"
#include "restart/restart_file.hpp"

namespace arena {

inline void save_counters(RestartWriter& out, const RunSummary& s, double wall_seconds) {
  out.put(s.steps), out.put(s.particle_updates), out.put(s.density_pairs), out.put(s.force_pairs);
  out.put(s.tree_rebuilds), out.put(s.list_builds), out.put(s.h_iterations), out.put(s.vacuum_particles);
  out.put(wall_seconds);
  out.put<std::uint64_t>(s.phases.size());
  for (const auto& [name, seconds] : s.phases) out.put_string(name), out.put(seconds);
  out.put<std::uint64_t>(s.snapshots.size());
  for (const auto& name : s.snapshots) out.put_string(name);
}

// Returns the wall seconds of the run before the restart.
inline double restore_counters(RestartReader& in, RunSummary& s) {
  s.steps = in.get<std::uint64_t>(), s.particle_updates = in.get<std::uint64_t>();
  s.density_pairs = in.get<std::uint64_t>(), s.force_pairs = in.get<std::uint64_t>();
  s.tree_rebuilds = in.get<std::uint64_t>(), s.list_builds = in.get<std::uint64_t>();
  s.h_iterations = in.get<std::uint64_t>(), s.vacuum_particles = in.get<std::uint64_t>();
  const double wall_before = in.get<double>();
  for (auto n = in.get<std::uint64_t>(); n > 0; --n) {
    auto name = in.get_string();
    s.phases[name] = in.get<double>();
  }
  for (auto n = in.get<std::uint64_t>(); n > 0; --n) s.snapshots.push_back(in.get_string());
  return wall_before;
}

}  // namespace arena
