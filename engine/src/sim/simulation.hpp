#pragma once
// Simulation<Scheme, Kernel>: one run, from the initial conditions (or a restart file) to the
// end. It owns the particles and runs the KDK step of docs/physics.md 3.2 through its parts, each
// of which owns its state and saves it in restart files:
//   neighbours/neighbour_search.hpp  tree upkeep, lists or walks, gather, partner screening
//   time/stepper.hpp                 the integer timeline, bins, limiter, kicks and (lazy) drift
//   sim/density_loop.hpp             density, h and gradient loops
//   sim/force_loop.hpp               the force loop (symmetric for GIZMO)
//   gravity/gravity_stage.hpp        self-gravity, when enabled
//   io/snapshot_schedule.hpp         when snapshots are due; io/snapshot_fields.hpp what they hold
//   diagnostics/statistics.hpp       statistics.txt and the conservation bounds
//   diagnostics/health.hpp           the checks of every step and the last good state
//   sim/run_clock.hpp                wall time, progress lines, when restart files are due
// A scheme only supplies per-particle and per-pair functions (see hydro/scheme_concept.hpp).
#include <malloc.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/version.hpp"
#include "diagnostics/format_number.hpp"
#include "diagnostics/health.hpp"
#include "diagnostics/last_good.hpp"
#include "diagnostics/run_summary.hpp"
#include "diagnostics/run_summary_restart.hpp"
#include "diagnostics/statistics.hpp"
#include "gravity/gravity_stage.hpp"
#include "hydro/scheme_concept.hpp"
#include "io/hdf5_io.hpp"
#include "io/snapshot_fields.hpp"
#include "io/snapshot_schedule.hpp"
#include "neighbours/neighbour_search.hpp"
#include "restart/restart_file.hpp"
#include "restart/termination.hpp"
#include "sim/density_loop.hpp"
#include "sim/force_loop.hpp"
#include "sim/run_clock.hpp"
#include "sim/run_config.hpp"
#include "time/stepper.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
class Simulation {
 public:
  using Part = typename S::Part;

  Simulation(RunConfig config, typename S::Params params, const InitialConditions& ic,
             std::map<std::string, std::string> resolved_parameters)
      : config_(with_h_max_for(std::move(config), ic.box)),
        params_(params),
        parameters_(std::move(resolved_parameters)),
        search_(ic.box, list_scale(config_)),
        stepper_(config_),
        schedule_(config_, stepper_.timeline()),
        statistics_(config_),
        clock_(config_) {
    parts_.resize(ic.x.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      Part& p = parts_[i];
      p.x = ic.x[i];
      p.v = p.v_full = ic.v[i];
      p.m = ic.m[i];
      p.h = ic.h[i] * config_.smoothing_length_scaling;
      p.id = ic.id[i];
      S::init_from_ic(p, ic.u[i]);
    }
    if (config_.gravity) gravity_.emplace(config_);
    summary_.scheme = std::string(S::name);
    summary_.kernel = std::string(K::name);
    summary_.git_commit = git_commit();
    summary_.num_particles = parts_.size();
    summary_.threads = omp_get_max_threads();
    summary_.parameter_file = config_.parameter_file;
    summary_.time_end = config_.time_end;
  }

  std::vector<Part>& particles() { return parts_; }
  const RunSummary& summary() const { return summary_; }
  const Stepper<S, K>& stepper() const { return stepper_; }
  double time() const { return stepper_.time(); }
  bool finished() const { return stepper_.finished(); }

  // Runs to the end (from the start, or on from restore()), writing snapshots, statistics,
  // restart files and run_summary.json. Throws NumericalError after writing the failure's
  // diagnostics, and Interrupted after SIGTERM, SIGINT or SIGHUP, once the restart file is written.
  void run() {
    std::filesystem::create_directories(config_.output_dir);
    clock_.start();
    try {
      if (resumed_)
        statistics_.resume(config_.output_dir + "/statistics.txt");
      else
        initialise();
      clock_.restart_interval_from_now();
      while (!finished()) {
        step();
        if (termination_requested()) {
          if (!finished()) write_restart_file();
          throw Interrupted(std::string("stopped by ") + termination_signal_name() +
                            " at t = " + format_number(time()) + " after step " + std::to_string(summary_.steps) +
                            "; continue with: arena run --restart " + config_.restart_dir);
        }
        if (!finished() && clock_.restart_due()) write_restart_file();
      }
    } catch (const NumericalError& e) {
      clock_.close(summary_, "failed", e.what(), time());
      write_failure_snapshots();
      write_run_summary(config_.output_dir + "/run_summary.json", summary_);
      throw;
    } catch (const Interrupted& e) {
      clock_.close(summary_, "interrupted", e.what(), time());
      write_run_summary(config_.output_dir + "/run_summary.json", summary_);
      throw;
    }
    statistics_.close();
    clock_.close(summary_, "ok", "", time());
    write_run_summary(config_.output_dir + "/run_summary.json", summary_);
    RunClock::log_done(summary_, config_.output_dir);
    if (config_.restarts && !config_.restart_keep) remove_restarts(config_.restart_dir);
  }

  // The t = 0 evaluation of docs/physics.md 3.2: everyone in bin 0, densities, forces, first steps.
  void initialise() {
    stepper_.advance_to(0);
    search_.start_step(0);
    rebuild_tree();
    collect_active();
    density_stage();
    for (auto& p : parts_) S::after_first_density(p);
    force_stage();
    statistics_.open(config_.output_dir + "/statistics.txt");
    write_due_outputs(0);
    finish_step();
    record_statistics(true);
  }

  // One step of the KDK loop (docs/physics.md 3.2).
  void step() {
    const IntegerTime ti_next = stepper_.next_sync_time(search_.tree());
    // Between steps the last step's rows are not needed (it passed every check); a snapshot
    // needs their memory (its writing was the peak of a run where every particle is active).
    if (schedule_.due(ti_next)) release_between_steps();
    write_due_outputs(ti_next);
    // Any particle moved at most max_speed x dt in this step, drifted yet or not (the lists' skin).
    search_.moved_at_most(stepper_.max_speed() * stepper_.timeline().duration(ti_next - stepper_.now()));
    stepper_.advance_to(ti_next);
    search_.start_step(ti_next);
    collect_active();
    density_stage();
    force_stage();
    finish_step();
    ++summary_.steps;
    record_statistics(finished());
    if (finished()) {
      drift_all(ti_next);
      release_between_steps();
      write_snapshot(config_.time_end);
    }
    clock_.log_progress(summary_, time(), stepper_.active_count(),
                        static_cast<double>(stepper_.now()) / static_cast<double>(max_ticks), finished());
  }

  // ---- restart files (issue 8) ----------------------------------------------------------------
  // Everything the next step reads, each part its own; so the continued run is bit-identical to
  // an uninterrupted one at the same thread count.
  void save_state(RestartWriter& out, double wall_seconds) const {
    out.put_header({std::filesystem::absolute(config_.parameter_file).string(), config_.overrides, std::string(S::name),
                    std::string(K::name), git_commit(), time(), summary_.steps});
    out.put(search_.box());
    out.put<std::uint64_t>(sizeof(Part));
    out.put<std::uint64_t>(parameters_.size());
    for (const auto& [key, value] : parameters_) out.put_string(key), out.put_string(value);
    out.put_vector(parts_);
    stepper_.save(out);
    search_.save(out);
    schedule_.save(out);
    statistics_.save(out);
    save_counters(out, summary_, wall_seconds);
    out.put(gravity_.has_value());
    if (gravity_) gravity_->save(out);
  }

  // Continues from a reader positioned after the header and the box (see run_typed).
  void restore(RestartReader& in) {
    auto fail = [&](const std::string& what) { throw InputError(in.origin() + ": " + what); };
    if (in.get<std::uint64_t>() != sizeof(Part)) fail("written by a different build of arena");
    std::map<std::string, std::string> saved;
    for (auto n = in.get<std::uint64_t>(); n > 0; --n) {
      auto key = in.get_string();
      saved[key] = in.get_string();
    }
    for (const auto& [key, value] : parameters_)
      if (saved.contains(key) && saved[key] != value)
        spdlog::warn("{}: {} was {} and is now {}: the continued run differs from an uninterrupted one", in.origin(),
                     key, saved[key], value);
    parts_ = in.get_vector<Part>();
    stepper_.restore(in);
    search_.restore(in, parts_);
    stepper_.index_leaves(search_.tree(), parts_);
    schedule_.restore(in);
    statistics_.restore(in);
    clock_.continued_after(restore_counters(in, summary_));
    if (in.get<bool>() != gravity_.has_value()) fail("Gravity.enabled differs from the interrupted run");
    if (gravity_) gravity_->restore(in);
    summary_.num_particles = parts_.size();
    resumed_ = true;
  }

 private:
  // In a periodic box a support must stay below half the period (one nearest image per pair).
  static RunConfig with_h_max_for(RunConfig config, const Box& box) {
    if (box.periodic) {
      const double half = 0.5 * std::min({box.size.x, box.size.y, box.size.z});
      config.h_solver.h_max =
          std::min(config.h_solver.h_max, 0.99 * half / (NeighbourSearch<Part, K>::search_margin * K::gamma));
    }
    return config;
  }
  // GIZMO's steps are several times shorter, so a thinner skin lasts as many steps (measured
  // best on Gresho N = 16 and Sod: 1.2 for GIZMO; for SPH 1.25, bench/issue19_results.md
  // session 13: Sod 16 du's lists expire with the tree rebuilds at 1.25 as at 1.3, with 11 %
  // fewer candidates to screen).
  static double list_scale(const RunConfig& config) {
    if (config.list_scale > 0) return config.list_scale;
    return ForceLoop<S, K>::symmetric ? 1.2 : 1.25;
  }

  // ---- the stages of a step -------------------------------------------------------------------
  // Frees the last step's rows ahead of a snapshot (that step passed every check), so that they
  // do not add to the snapshot's buffers at the peak of memory; freed into the heap, their pages
  // stay resident until malloc_trim hands them back. (Freeing the force loop's partner sources
  // and states there too, or before every tree rebuild, raised Sedov 64^3's peak by 15 MB and
  // cost 30 % of a Sedov 32^3 run in refaults: bench/issue19_results.md, session 14.)
  void release_between_steps() {
    last_good_.release();
    return_free_pages();
  }

  // The heap's free pages back to the system: after a release and after a snapshot's buffers
  // (each snapshot left 1.7 MB more resident at Sod 73 728 particles, the holes of its scratch).
  static void return_free_pages() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
  }

  void rebuild_tree() {
    search_.rebuild(parts_, summary_);
    stepper_.index_leaves(search_.tree(), parts_);
  }

  // The active particles, the leaves this step reaches drifted, and a copy of the active
  // particles: the state the step starts from.
  void collect_active() {
    stepper_.collect_active(search_.tree(), parts_);
    drift_for_step();
    if (search_.needs_rebuild()) {  // particles moved far from the tree's build: a new Morton order
      drift_all(stepper_.now());
      rebuild_tree();
      stepper_.collect_active(search_.tree(), parts_);
    }
    summary_.particle_updates += stepper_.active_count();
    const auto start = omp_get_wtime();
    last_good_.remember(parts_, stepper_.active());
    phase("health") += omp_get_wtime() - start;
  }

  void density_stage() {
    search_.choose_source(1.0, stepper_.active_count(), summary_);
    auto again = density_.run(parts_, search_, stepper_, config_.h_solver, summary_);
    while (!again.empty()) {  // h solves that reached beyond the leaves drifted for this step
      std::vector<std::int32_t> leaves;
      for (const auto i : again)
        if (leaves.empty() || leaves.back() != search_.leaf_of(i)) leaves.push_back(search_.leaf_of(i));
      drift_now(search_.widen_reach(leaves, stepper_.h_growth()));
      again = density_.run(parts_, search_, stepper_, config_.h_solver, summary_, &again);
    }
  }

  void force_stage() {
    search_.refit(parts_, true);  // supports changed in the h solve; the partners' state for the force loop
    search_.choose_source(1.0, stepper_.active_count(), summary_);
    if constexpr (S::has_gradient_loop) density_.gradient(parts_, search_, stepper_, params_, summary_);
    force_.run(parts_, search_, stepper_, params_, summary_);
    if (gravity_) {
      const auto start = omp_get_wtime();
      gravity_->compute(parts_, [this](const Part& p) { return stepper_.is_active(p); });
      phase("gravity") += omp_get_wtime() - start;
    }
  }

  // The health checks, kick2; then (unless the run ends) the new steps, the limiter, kick1.
  void finish_step() {
    const auto start = omp_get_wtime();
    check_health<S>(parts_, stepper_.active(), config_, time(), summary_);
    phase("health") += omp_get_wtime() - start;
    stepper_.close_steps(parts_);
    if (!finished()) {
      const GravityStage* gravity = gravity_ ? &*gravity_ : nullptr;
      stepper_.open_steps(parts_, params_, search_, gravity, [this](std::uint32_t j, const Part& p) {
        last_good_.add(j, p);  // woken by the limiter: part of the step's starting state
      });
    }
    phase("kick_drift") += omp_get_wtime() - start;
  }

  // ---- the drift (docs/physics.md 3.7) ------------------------------------------------------------
  // A step drifts only the leaves within reach of its active particles, where one drift over
  // several steps is the drifts of each step in turn (S::drift_is_additive: GIZMO's P from the
  // last step's interval is given that interval, 2.5; not its path-dependent options). Runs with
  // self-gravity (every particle is a source) and steps that may build the Verlet lists (a build
  // reads all) drift every particle.
  bool lazy_drift() const {
    if constexpr (requires { S::drift_is_additive(params_); })
      return config_.lazy_drift && S::drift_is_additive(params_);
    return config_.lazy_drift;
  }

  void drift_for_step() {
    if (!lazy_drift() || gravity_ || search_.may_build_lists(stepper_.active_count())) return drift_all(stepper_.now());
    const auto start = omp_get_wtime();
    drift_now(search_.touched_leaves(
        stepper_.active_leaves(), stepper_.leaf_speed(),
        [this](IntegerTime ticks) { return stepper_.timeline().duration(ticks); }, stepper_.h_growth()));
    phase("kick_drift") += omp_get_wtime() - start;
  }

  // The stale `leaves` drifted to this step's tick.
  void drift_now(const std::vector<std::int32_t>& leaves) { drift(leaves, stepper_.now()); }

  void drift_all(IntegerTime ti) {
    if (ti == search_.now() && search_.all_current()) return;
    const auto start = omp_get_wtime();
    drift(search_.tree().leaves(), ti);
    phase("kick_drift") += omp_get_wtime() - start;
  }

  void drift(const std::vector<std::int32_t>& leaves, IntegerTime ti) {
    search_.leaves_drifted(leaves, ti, stepper_.drift_leaves(parts_, leaves, ti, search_), parts_);
  }

  void record_statistics(bool force) {
    if (statistics_.reads_all(time(), force)) drift_all(stepper_.now());
    statistics_.record(parts_, summary_.steps, time(), stepper_.active_count(), force);
  }

  // ---- outputs --------------------------------------------------------------------------------
  // Snapshots due at or before `ti_next` (not the end, which step() writes once synchronised).
  void write_due_outputs(IntegerTime ti_next) {
    while (const auto tick = schedule_.due(ti_next)) {
      drift_all(*tick);
      write_snapshot(stepper_.timeline().time(*tick));
      schedule_.taken();
    }
  }

  void write_snapshot(double t) {
    const std::string file = schedule_.next_name();
    write_snapshot_file(config_.output_dir + "/" + file, t);
    summary_.snapshots.push_back(file);
    spdlog::info("snapshot {} written at t = {:.6g} (step {})", file, t, summary_.steps);
  }

  // `last_good`: the rows it remembered replace the particles' own.
  void write_snapshot_file(const std::string& path, double t, const LastGood<Part>* last_good = nullptr) {
    const auto start = omp_get_wtime();
    auto data = snapshot_data<S, K>(parts_, t, search_.box(), config_, parameters_, gravity_.has_value());
    if (last_good) last_good->restore_into(data);
    arena::write_snapshot(path, data);
    return_free_pages();
    phase("io") += omp_get_wtime() - start;
  }

  // <base>_failed.hdf5: the state as the failed check saw it; <base>_last_good.hdf5: the state the
  // failing step started from (every check passed), drifted to the time of the failure.
  void write_failure_snapshots() {
    drift_all(stepper_.now());
    const std::string base = config_.output_dir + "/" + config_.snapshot_basename;
    write_snapshot_file(base + "_failed.hdf5", time());
    write_snapshot_file(base + "_last_good.hdf5", time(), &last_good_);
  }

  // ---- restart files ---------------------------------------------------------------------------
  void write_restart_file() {
    const auto start = omp_get_wtime();
    RestartWriter out;
    save_state(out, clock_.wall_seconds());
    write_restart(config_.restart_dir, out);
    clock_.restart_interval_from_now();
    phase("restart") += omp_get_wtime() - start;
  }

  double& phase(const char* name) { return summary_.phases[name]; }

  RunConfig config_;
  typename S::Params params_;
  std::map<std::string, std::string> parameters_;  // the resolved parameter file, for snapshots
  std::vector<Part> parts_;
  NeighbourSearch<Part, K> search_;
  Stepper<S, K> stepper_;
  DensityLoop<S, K> density_;
  ForceLoop<S, K> force_;
  std::optional<GravityStage> gravity_;
  SnapshotSchedule schedule_;
  Statistics<S> statistics_;
  LastGood<Part> last_good_{snapshot_fields<S>(config_.gravity), fields_fixed_in_step()};
  RunSummary summary_;
  RunClock clock_;
  bool resumed_ = false;
};

}  // namespace arena
