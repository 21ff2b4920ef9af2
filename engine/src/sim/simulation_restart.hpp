#pragma once
// Simulation's restart files (issue 8): what a continued run needs to be bit-identical to an
// uninterrupted one. Included at the end of sim/simulation.hpp.
#include "sim/simulation.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::save_state(RestartWriter& out, double wall_seconds) const {
  out.put_header({std::filesystem::absolute(config_.parameter_file).string(), config_.overrides, std::string(S::name),
                  std::string(K::name), ARENA_GIT_COMMIT, time(), summary_.steps});
  out.put(box_);
  out.put<std::uint64_t>(sizeof(Part));
  out.put<std::uint64_t>(parameters_.size());
  for (const auto& [key, value] : parameters_) out.put_string(key), out.put_string(value);
  out.put(ti_current_), out.put(ti_drift_), out.put<std::uint64_t>(next_output_), out.put(snapshot_count_);
  out.put(snapshot_time_), out.put(next_statistics_time_), out.put(previous_step_time_);
  out.put(initial_totals_), out.put(have_initial_totals_), out.put(rebuild_distance2_), out.put(needs_rebuild_);
  out.put<std::uint64_t>(active_count_);
  out.put(summary_.steps), out.put(summary_.particle_updates), out.put(summary_.density_pairs);
  out.put(summary_.force_pairs), out.put(summary_.tree_rebuilds), out.put(summary_.list_builds);
  out.put(summary_.h_iterations);
  out.put(wall_seconds);
  out.put<std::uint64_t>(summary_.phases.size());
  for (const auto& [name, seconds] : summary_.phases) out.put_string(name), out.put(seconds);
  out.put<std::uint64_t>(summary_.snapshots.size());
  for (const auto& name : summary_.snapshots) out.put_string(name);
  out.put(statistics_.offset());
  out.put_vector(parts_);
  out.put_vector(x_at_build_);
  out.put(gravity_.has_value());
  if (gravity_) gravity_->save(out);
}

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::restore(RestartReader& in) {
  auto fail = [&](const std::string& what) { throw InputError(in.origin() + ": " + what); };
  if (in.get<std::uint64_t>() != sizeof(Part)) fail("written by a different build of arena");
  std::map<std::string, std::string> saved;
  for (auto n = in.get<std::uint64_t>(); n > 0; --n) {
    auto key = in.get_string();
    saved[key] = in.get_string();
  }
  for (const auto& [key, value] : parameters_)
    if (saved.contains(key) && saved[key] != value)
      spdlog::warn("{}: {} was {} and is now {}: the continued run differs from an uninterrupted one", in.origin(), key,
                   saved[key], value);
  ti_current_ = in.get<IntegerTime>(), ti_drift_ = in.get<IntegerTime>();
  next_output_ = in.get<std::uint64_t>(), snapshot_count_ = in.get<int>();
  snapshot_time_ = in.get<double>(), next_statistics_time_ = in.get<double>();
  previous_step_time_ = in.get<double>();
  initial_totals_ = in.get<Totals>(), have_initial_totals_ = in.get<bool>();
  rebuild_distance2_ = in.get<double>(), needs_rebuild_ = in.get<bool>();
  active_count_ = in.get<std::uint64_t>();
  summary_.steps = in.get<std::uint64_t>(), summary_.particle_updates = in.get<std::uint64_t>();
  summary_.density_pairs = in.get<std::uint64_t>(), summary_.force_pairs = in.get<std::uint64_t>();
  summary_.tree_rebuilds = in.get<std::uint64_t>(), summary_.list_builds = in.get<std::uint64_t>();
  summary_.h_iterations = in.get<std::uint64_t>();
  wall_before_ = in.get<double>();
  for (auto n = in.get<std::uint64_t>(); n > 0; --n) {
    auto name = in.get_string();
    summary_.phases[name] = in.get<double>();
  }
  for (auto n = in.get<std::uint64_t>(); n > 0; --n) summary_.snapshots.push_back(in.get_string());
  statistics_offset_ = in.get<long>();
  parts_ = in.get_vector<Part>();
  x_at_build_ = in.get_vector<Vec3>();
  if (in.get<bool>() != gravity_.has_value()) fail("Gravity.enabled differs from the interrupted run");
  if (gravity_) gravity_->restore(in);
  summary_.num_particles = parts_.size();
  positions_ = x_at_build_;
  supports_.resize(parts_.size());
  for (std::size_t i = 0; i < parts_.size(); ++i) supports_[i] = K::gamma * parts_[i].h;
  tree_.build(positions_, supports_, box_);
  refit_tree();
  index_leaves();
  resumed_ = true;
}

}  // namespace arena
