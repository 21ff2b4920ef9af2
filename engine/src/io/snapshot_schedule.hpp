#pragma once
// When snapshots are due (Snapshots.output_list and delta_time, as ticks of the timeline; the
// end is written by the run once synchronised) and what they are called: <basename>_NNNN.hdf5.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "restart/restart_file.hpp"
#include "sim/run_config.hpp"
#include "time/timeline.hpp"

namespace arena {

class SnapshotSchedule {
 public:
  SnapshotSchedule(const RunConfig& config, const Timeline& timeline) : basename_(config.snapshot_basename) {
    std::vector<double> times = config.output_list;
    if (config.output_delta_time > 0)
      for (double t = config.time_begin; t < config.time_end; t += config.output_delta_time) times.push_back(t);
    for (double t : times)
      if (t < config.time_end) ticks_.push_back(timeline.ticks_at(t));
    std::sort(ticks_.begin(), ticks_.end());
    ticks_.erase(std::unique(ticks_.begin(), ticks_.end()), ticks_.end());
  }

  // The tick of the next snapshot due at or before ti (then call taken()), if any.
  std::optional<IntegerTime> due(IntegerTime ti) const {
    if (next_ < ticks_.size() && ticks_[next_] <= ti) return ticks_[next_];
    return std::nullopt;
  }
  void taken() { ++next_; }

  // The next snapshot's file name (each call numbers one more).
  std::string next_name() {
    char name[32];
    std::snprintf(name, sizeof name, "_%04d.hdf5", count_++);
    return basename_ + name;
  }

  void save(RestartWriter& out) const { out.put<std::uint64_t>(next_), out.put(count_); }
  void restore(RestartReader& in) { next_ = in.get<std::uint64_t>(), count_ = in.get<int>(); }

 private:
  std::string basename_;
  std::vector<IntegerTime> ticks_;
  std::size_t next_ = 0;  // the first of ticks_ not yet written
  int count_ = 0;         // snapshots written
};

}  // namespace arena
