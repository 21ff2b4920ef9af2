#include "sim/run_clock.hpp"

#include <spdlog/spdlog.h>

namespace arena {

double RunClock::wall_seconds() const {
  return wall_before_ + std::chrono::duration<double>(clock::now() - start_).count();
}

bool RunClock::restart_due() const {
  return restarts_ && clock::now() - last_restart_ >= std::chrono::duration<double>(restart_delta_);
}

void RunClock::log_progress(const RunSummary& summary, double time, std::size_t active, double fraction,
                            bool finished) {
  const auto now = clock::now();
  if (!finished && now - last_log_ < std::chrono::seconds(5)) return;
  last_log_ = now;
  const double wall = std::chrono::duration<double>(now - created_).count();
  spdlog::info("step {:6d}  t = {:.6g}  active {:7d}  wall {:7.2f} s  {:5.1f} %  ETA {:.0f} s", summary.steps, time,
               active, wall, 100 * fraction, fraction > 0 ? wall * (1 - fraction) / fraction : 0.0);
}

void RunClock::close(RunSummary& summary, const char* status, const std::string& reason, double time) const {
  summary.status = status;
  summary.reason = reason;
  summary.wall_seconds = wall_seconds();
  summary.pair_interactions = summary.density_pairs + summary.force_pairs;
  summary.peak_memory_mb = peak_memory_mb();
  summary.time_reached = time;
}

void RunClock::log_done(const RunSummary& summary, const std::string& output_dir) {
  const double wall = summary.wall_seconds;
  spdlog::info(
      "done: {} steps, wall {:.2f} s, {:.3g} particle updates/s, peak memory {:.0f} MB, {} snapshots + "
      "run_summary.json, statistics.txt in {}",
      summary.steps, wall, wall > 0 ? summary.particle_updates / wall : 0.0, summary.peak_memory_mb,
      summary.snapshots.size(), output_dir);
}

}  // namespace arena
