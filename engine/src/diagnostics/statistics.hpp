#pragma once
// Statistics<S>: the rows of statistics.txt (the first and last step, and every
// Statistics.delta_time) and the conservation bounds of the health checks, measured against
// the first row.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "diagnostics/format_number.hpp"
#include "diagnostics/statistics_file.hpp"
#include "hydro/scheme_concept.hpp"
#include "restart/restart_file.hpp"
#include "sim/run_config.hpp"

namespace arena {

template <Scheme S>
class Statistics {
 public:
  using Part = typename S::Part;

  explicit Statistics(const RunConfig& config)
      : delta_time_(config.statistics_delta_time),
        max_energy_drift_(config.max_energy_drift),
        max_mass_drift_(config.max_mass_drift),
        max_momentum_drift_(config.max_momentum_drift) {}

  void open(const std::string& path) { file_.open(path); }
  // A restarted run's file, cut to the row the restart file was written after.
  void resume(const std::string& path) {
    if (!file_.resume(path, offset_)) throw InputError(path + ": missing; cannot continue the restarted run");
  }
  void close() { file_.close(); }

  // After a step: a row when `force`d or due, and the conservation bounds (every step when any
  // is set, as they need the totals; else at the rows). Throws NumericalError on a drift.
  // Whether record() at t reads every particle (a row, or the drift bounds between rows).
  bool reads_all(double t, bool force) const {
    return force || (delta_time_ > 0 && t >= next_time_) || (have_initial_ && conservation_checked());
  }
  void record(const std::vector<Part>& parts, std::uint64_t step, double t, std::size_t active, bool force) {
    const bool row = force || (delta_time_ > 0 && t >= next_time_);
    if (!row) {  // between rows, only the drift bounds need the totals
      if (have_initial_ && conservation_checked()) check_conservation(totals_now(parts), t);
      return;
    }
    if (delta_time_ > 0)
      while (next_time_ <= t) next_time_ += delta_time_;
    Totals totals = totals_now(parts);
    totals.step = step;
    totals.time = t;
    totals.dt = t - previous_time_;
    previous_time_ = t;
    totals.active = active;
    file_.write(totals);
    if (!have_initial_) {
      initial_ = totals;
      have_initial_ = true;
    } else {
      check_conservation(totals, t);
    }
  }

  // ---- restart --------------------------------------------------------------------------------
  void save(RestartWriter& out) const {
    out.put(next_time_), out.put(previous_time_), out.put(initial_), out.put(have_initial_);
    out.put(file_.offset());
  }
  void restore(RestartReader& in) {
    next_time_ = in.get<double>(), previous_time_ = in.get<double>();
    initial_ = in.get<Totals>(), have_initial_ = in.get<bool>();
    offset_ = in.get<long>();
  }

 private:
  bool conservation_checked() const { return max_energy_drift_ > 0 || max_mass_drift_ > 0 || max_momentum_drift_ > 0; }

  static Totals totals_now(const std::vector<Part>& parts) {
    Totals totals;
    for (const auto& p : parts) {
      totals.mass += p.m;
      totals.momentum += p.m * p.v;
      totals.momentum_scale += p.m * norm(p.v);
      totals.kinetic += 0.5 * p.m * norm2(p.v);
      totals.thermal += p.m * S::internal_energy(p);
      totals.potential += 0.5 * p.m * p.potential;
    }
    return totals;
  }

  void check_conservation(const Totals& totals, double t) const {
    auto drifted = [&](const char* what, double bound, double before, double now, double scale) {
      if (bound > 0 && std::abs(now - before) > bound * scale)
        throw NumericalError(std::string("health check: total ") + what + " drifted from " + format_number(before) +
                             " to " + format_number(now) + " (bound " + format_number(bound) +
                             " relative) at t = " + format_number(t));
    };
    drifted("energy", max_energy_drift_, initial_.total(), totals.total(), std::abs(initial_.total()));
    drifted("mass", max_mass_drift_, initial_.mass, totals.mass, initial_.mass);
    const double scale = std::max({initial_.momentum_scale, totals.momentum_scale, 1e-300});
    for (int a = 0; a < 3; ++a)
      drifted("momentum", max_momentum_drift_, initial_.momentum[a], totals.momentum[a], scale);
  }

  double delta_time_, max_energy_drift_, max_mass_drift_, max_momentum_drift_;
  StatisticsFile file_;
  double next_time_ = 0;      // of the next row when delta_time_ > 0
  double previous_time_ = 0;  // of the last row
  Totals initial_;            // the first row: what the bounds measure drift from
  bool have_initial_ = false;
  long offset_ = 0;  // restored: where the file is cut when the run resumes
};

}  // namespace arena
