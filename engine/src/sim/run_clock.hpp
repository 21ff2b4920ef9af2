#pragma once
// RunClock: the wall-clock side of a run, which changes no result: the wall time (the part
// before a restart included), the progress line every few seconds, when the next restart file is
// due, and the summary's closing fields and line.
#include <chrono>
#include <cstddef>
#include <string>

#include "diagnostics/run_summary.hpp"
#include "sim/run_config.hpp"

namespace arena {

class RunClock {
 public:
  explicit RunClock(const RunConfig& config)
      : restarts_(config.restarts), restart_delta_(config.restart_delta_wall_seconds) {}

  // This process's part of the run begins: its wall time counts from here.
  void start() { start_ = clock::now(); }
  // A continued run: `seconds` of wall time went before the restart.
  void continued_after(double seconds) { wall_before_ = seconds; }
  // Wall seconds of the whole run so far.
  double wall_seconds() const;

  // Restarts.delta_wall_seconds after the last restart file (or after now()) the next is due.
  bool restart_due() const;
  void restart_interval_from_now() { last_restart_ = clock::now(); }

  // Every few seconds, and when `finished`: step, time, active particles, wall time, ETA from
  // the `fraction` of the timeline done; a long run's log shows it is alive without a line per step.
  void log_progress(const RunSummary& summary, double time, std::size_t active, double fraction, bool finished);

  // The summary's closing fields: status, reason, wall time, pair count, peak memory, time reached.
  void close(RunSummary& summary, const char* status, const std::string& reason, double time) const;
  // The line a user reads last: what the run did, how fast, what it wrote into `output_dir`.
  static void log_done(const RunSummary& summary, const std::string& output_dir);

 private:
  using clock = std::chrono::steady_clock;
  bool restarts_;
  double restart_delta_;
  clock::time_point created_ = clock::now(), start_ = clock::now(), last_log_ = clock::now(),
                    last_restart_ = clock::now();
  double wall_before_ = 0;
};

}  // namespace arena
