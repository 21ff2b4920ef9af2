#pragma once
// Simulation<Scheme, Kernel>: the one set of loops every scheme runs through. It owns the
// particles, the neighbour tree, the integer timeline and the outputs; a scheme only supplies
// per-particle and per-pair functions (see hydro/scheme_concept.hpp). docs/physics.md section 3 is
// the contract for the time integration.
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "core/errors.hpp"
#include "diagnostics/run_summary.hpp"
#include "gravity/gravity_stage.hpp"
#include "hydro/gather_columns.hpp"
#include "hydro/h_solver.hpp"
#include "hydro/scheme_concept.hpp"
#include "io/hdf5_io.hpp"
#include "neighbours/neighbour_lists.hpp"
#include "neighbours/tree.hpp"
#include "restart/restart_file.hpp"
#include "restart/termination.hpp"
#include "sim/run_config.hpp"
#include "sim/statistics.hpp"
#include "time/timeline.hpp"

namespace arena {

// Per work block and particle, what a symmetric force loop's pairs left for partners (schemes with
// a PairShare only).
template <class S>
struct SharesOf {
  using type = std::monostate;
};
template <class S>
  requires requires { typename S::PairShare; }
struct SharesOf<S> {
  using type = std::vector<std::vector<typename S::PairShare>>;
};

template <Scheme S, kernels::Kernel K>
class Simulation {
 public:
  using Part = typename S::Part;

  Simulation(RunConfig config, typename S::Params params, const InitialConditions& ic,
             std::map<std::string, std::string> resolved_parameters)
      : config_(std::move(config)), params_(params), parameters_(std::move(resolved_parameters)) {
    box_ = ic.box;
    timeline_ = {config_.time_begin, config_.time_end};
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
    // In a periodic box a support must stay below half the period (one nearest image per pair).
    if (box_.periodic) {
      const double half = 0.5 * std::min({box_.size.x, box_.size.y, box_.size.z});
      config_.h_solver.h_max = std::min(config_.h_solver.h_max, 0.99 * half / (search_margin * K::gamma));
    }
    summary_.scheme = std::string(S::name);
    summary_.kernel = std::string(K::name);
    summary_.git_commit = ARENA_GIT_COMMIT;
    summary_.num_particles = parts_.size();
    summary_.threads = omp_get_max_threads();
    summary_.parameter_file = config_.parameter_file;
    summary_.time_end = config_.time_end;
    build_output_schedule();
  }

  std::vector<Part>& particles() { return parts_; }
  const RunSummary& summary() const { return summary_; }
  double time() const { return timeline_.time(ti_current_); }
  bool finished() const { return ti_current_ >= max_ticks; }

  // Runs to the end (from the start, or on from restore()), writing snapshots, statistics,
  // restart files and run_summary.json. Throws NumericalError after writing the failure's
  // diagnostics, and Interrupted after a SIGTERM, once the restart file is written.
  void run() {
    std::filesystem::create_directories(config_.output_dir);
    const auto start = clock::now();
    try {
      if (resumed_) {
        if (!statistics_.resume(config_.output_dir + "/statistics.txt", statistics_offset_))
          throw InputError(config_.output_dir + "/statistics.txt: missing; cannot continue the restarted run");
      } else {
        initialise();
      }
      last_restart_ = clock::now();
      while (!finished()) {
        step();
        if (termination_requested()) {
          if (!finished()) write_restart_file(start);
          throw Interrupted("stopped by SIGTERM at t = " + number(time()) + " after step " +
                            std::to_string(summary_.steps) + "; continue with: arena run --restart " +
                            config_.restart_dir);
        }
        if (!finished() && restart_due()) write_restart_file(start);
      }
    } catch (const NumericalError& e) {
      summary_.status = "failed";
      summary_.reason = e.what();
      finish_summary(start);
      write_failure_snapshots();
      write_run_summary(config_.output_dir + "/run_summary.json", summary_);
      throw;
    } catch (const Interrupted& e) {
      summary_.status = "interrupted";
      summary_.reason = e.what();
      finish_summary(start);
      write_run_summary(config_.output_dir + "/run_summary.json", summary_);
      throw;
    }
    statistics_.close();
    finish_summary(start);
    write_run_summary(config_.output_dir + "/run_summary.json", summary_);
    if (config_.restarts && !config_.restart_keep) remove_restart_files();
  }

  // ---- restart files (issue 8) ----------------------------------------------------------------
  // Everything the next step reads. The tree is rebuilt from the positions of its last build and
  // refitted, which reproduces the interrupted run's tree exactly; so the continued run is
  // bit-identical to an uninterrupted one at the same thread count.
  void save_state(RestartWriter& out, double wall_seconds) const;

  // Continues from a reader positioned after the header and the box (see run_typed).
  void restore(RestartReader& in);

  // The t = 0 evaluation of docs/physics.md 3.2: everyone in bin 0, densities, forces, first steps.
  void initialise() {
    ti_current_ = 0;
    rebuild_tree();
    collect_active();
    remember_active();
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
    const IntegerTime ti_next = next_sync_time();
    write_due_outputs(ti_next);
    drift_all(ti_next);
    ti_current_ = ti_next;
    update_tree();
    collect_active();
    remember_active();
    density_stage();
    force_stage();
    finish_step();
    ++summary_.steps;
    record_statistics(finished());
    if (finished()) write_snapshot(config_.time_end);
    log_progress();
  }

 private:
  using clock = std::chrono::steady_clock;

  bool restart_due() const {
    return config_.restarts &&
           clock::now() - last_restart_ >= std::chrono::duration<double>(config_.restart_delta_wall_seconds);
  }

  void write_restart_file(clock::time_point start) {
    const auto t0 = omp_get_wtime();
    RestartWriter out;
    save_state(out, wall_before_ + std::chrono::duration<double>(clock::now() - start).count());
    write_restart(config_.restart_dir, out);
    last_restart_ = clock::now();
    phase("restart") += omp_get_wtime() - t0;
  }

  void remove_restart_files() const {
    namespace fs = std::filesystem;
    std::error_code ec;
    for (const char* name : {"restart.bin", "restart.prev.bin", "restart.bin.tmp"})
      fs::remove(fs::path(config_.restart_dir) / name, ec);
    if (fs::is_directory(config_.restart_dir, ec) && fs::is_empty(config_.restart_dir, ec))
      fs::remove(config_.restart_dir, ec);
  }

  // ---- diagnostics of a failure -------------------------------------------------------------
  // Only the active particles (and those the limiter wakes) change after the drift, so a copy of
  // them is the state the failing step started from, at O(active) cost per step.
  void remember_active();

  // <base>_failed.hdf5: the state as the failed check saw it; <base>_last_good.hdf5: the state the
  // failing step started from (every check passed), drifted to the time of the failure.
  void write_failure_snapshots();

  // Times and energies in messages: enough digits to tell 1e-9 from 0.
  static std::string number(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
  }
  static constexpr double search_margin = 1.15;  // density candidates gathered to 1.15 H
  // Verlet lists reach list_scale H at their build: what lies beyond the density gather is the
  // skin that particle motion and growing h use up before the lists must be rebuilt. GIZMO's
  // steps are several times shorter, so a thinner skin lasts as many steps (measured best on
  // Gresho N = 16 and Sod: 1.2 for GIZMO, 1.3 for SPH). Results do not depend on it.
  double list_scale() const {
    if (config_.list_scale > 0) return config_.list_scale;
    return symmetric_force ? 1.2 : 1.3;
  }

  // ---- neighbour tree -------------------------------------------------------------------
  void rebuild_tree() {
    const auto start = omp_get_wtime();
    std::vector<Vec3> x(parts_.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) x[i] = parts_[i].x;
    const auto order = NeighbourTree::morton_order(x, box_);
    std::vector<Part> sorted(parts_.size());
    for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = parts_[order[k]];
    parts_.swap(sorted);
    x_at_build_.resize(parts_.size());
    positions_.resize(parts_.size());
    supports_.resize(parts_.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      x_at_build_[i] = positions_[i] = parts_[i].x;
      supports_[i] = K::gamma * parts_[i].h;
    }
    std::vector<double> h(parts_.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) h[i] = parts_[i].h;
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    rebuild_distance2_ = std::pow(0.25 * h[h.size() / 2], 2);
    tree_.build(positions_, supports_, box_);
    index_leaves();
    needs_rebuild_ = false;
    lists_valid_ = false;  // particle indices changed
    ++summary_.tree_rebuilds;
    phase("tree") += omp_get_wtime() - start;
  }

  // Per particle its leaf, per leaf its smallest time bin: after every tree build.
  void index_leaves() {
    leaf_of_.resize(parts_.size());
    for (const auto leaf : tree_.leaves())
      for (auto i = tree_.nodes()[leaf].begin; i < tree_.nodes()[leaf].end; ++i) leaf_of_[i] = leaf;
    leaf_min_bin_.assign(tree_.nodes().size(), 0);
    for (const auto leaf : tree_.leaves()) update_leaf_min_bin(leaf);
  }

  // Refit every step; rebuild the Morton order only when particles moved far from the build.
  void update_tree() {
    if (needs_rebuild_) return rebuild_tree();
    const auto start = omp_get_wtime();
    refit_tree();
    phase("tree") += omp_get_wtime() - start;
  }

  // Before the force loop (h and the bins stay fixed until it ends) the same pass also fills the
  // partners' dense state, so that screening a partner does not touch its particle.
  void refit_tree(bool before_force_loop = false) {
    if (before_force_loop) partners_.resize(parts_.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      const Part& p = parts_[i];
      positions_[i] = tree_position(i);
      supports_[i] = K::gamma * p.h;
      if (before_force_loop) partners_[i] = {arena::end_of_step(p), 1.0 / p.h, p.time_bin};
    }
    tree_.refit(positions_, supports_);
  }

  // The tree's coordinates stay continuous between builds: a particle that wrapped around the
  // periodic box since the build keeps its unwrapped position here (p.x is wrapped), so that its
  // leaf's box stays small and the Morton order need not be rebuilt when particles wrap. Pair
  // separations are taken from these coordinates, nearest image.
  Vec3 tree_position(std::size_t i) const {
    Vec3 x = parts_[i].x;
    if (!box_.periodic) return x;
    for (int a = 0; a < 3; ++a) {
      const double L = box_.size[a], d = x[a] - x_at_build_[i][a];
      if (d > 0.5 * L) x[a] -= L;
      else if (d < -0.5 * L) x[a] += L;
    }
    return x;
  }

  bool is_active(const Part& p) const { return arena::end_of_step(p) == ti_current_; }

  // A particle of bin b is active exactly at the multiples of its step, so a leaf holds active
  // particles exactly when its smallest bin is active: most leaves are skipped without a scan.
  bool bin_active(TimeBin bin) const { return bin <= 0 || ti_current_ % bin_step(bin) == 0; }

  void update_leaf_min_bin(std::int32_t leaf) {
    TimeBin min_bin = max_time_bin;
    for (auto i = tree_.nodes()[leaf].begin; i < tree_.nodes()[leaf].end; ++i)
      min_bin = std::min(min_bin, parts_[i].time_bin);
    leaf_min_bin_[leaf] = min_bin;
  }

  // The next time any particle ends its step: the next multiple of the smallest step of a leaf.
  IntegerTime next_sync_time() const {
    IntegerTime next = max_ticks;
    for (const auto leaf : tree_.leaves()) {
      const IntegerTime step = bin_step(leaf_min_bin_[leaf]);
      if (step > 0) next = std::min(next, (ti_current_ / step + 1) * step);
    }
    return next;
  }

  // The active leaves, and the active particles in leaf order.
  void collect_active() {
    active_leaves_.clear();
    active_.clear();
    for (const auto leaf : tree_.leaves()) {
      if (!bin_active(leaf_min_bin_[leaf])) continue;
      const auto& node = tree_.nodes()[leaf];
      const std::size_t before = active_.size();
      for (auto i = node.begin; i < node.end; ++i)
        if (is_active(parts_[i])) active_.push_back(i);
      if (active_.size() > before) active_leaves_.push_back(leaf);
    }
    active_count_ = active_.size();
    summary_.particle_updates += active_count_;
  }

  // Separation x_i - x_j for a particle of a hit leaf (nearest image). Exactly antisymmetric in
  // i and j (IEEE subtraction is), so both sides of a pair agree on whether it is in range.
  Vec3 separation(const Vec3& xi, const Vec3& xj, const LeafHit& hit) const {
    if (hit.needs_nearest_image) return box_.nearest(xi - xj);
    return (xi - xj) - hit.shift;
  }

  // ---- neighbour source: Verlet lists or tree walks --------------------------------------
  // Picks this loop's source of candidates. The lists serve while every particle's margin x H
  // plus twice the largest displacement since their build fits in its list
  // (NeighbourLists::covers); the density loop gathers within what the list reaches, beyond H.
  // Otherwise they are rebuilt, for all particles, when at least a quarter are active; a step
  // with fewer active particles walks the tree for them instead (a rebuild would cost more).
  void choose_neighbour_source(double margin) {
    bool valid = lists_valid_;
    if (valid) {
#pragma omp parallel for schedule(static) reduction(&& : valid)
      for (std::size_t i = 0; i < parts_.size(); ++i)
        valid = valid && lists_.covers(static_cast<std::uint32_t>(i), margin * supports_[i], list_drift_);
    }
    lists_in_use_ = valid;
    if (valid || 4 * active_count_ < parts_.size()) return;
    const auto start = omp_get_wtime();
    lists_.build(tree_, positions_, supports_, list_scale());
    list_drift_ = 0;
    lists_valid_ = lists_in_use_ = true;
    ++summary_.list_builds;
    phase("lists") += omp_get_wtime() - start;
  }

  // Walks the tree for the active particles of active leaf l (their supports times `margin`),
  // unless the lists are in use; returns the leaf.
  const TreeNode& walk_active_leaf(std::size_t l, WalkKind kind, double margin, std::vector<LeafHit>& hits) const {
    const TreeNode& node = tree_.nodes()[active_leaves_[l]];
    hits.clear();
    if (lists_in_use_) return node;
    constexpr double inf = std::numeric_limits<double>::infinity();
    Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    double H_max = 0;
    for (auto i = node.begin; i < node.end; ++i) {
      if (!is_active(parts_[i])) continue;
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], positions_[i][a]), hi[a] = std::max(hi[a], positions_[i][a]);
      H_max = std::max(H_max, supports_[i]);
    }
    tree_.walk(lo, hi, margin * H_max, kind, hits);
    return node;
  }

  // Calls f(j, dx) for every candidate partner j != i: i's list (from_list), else the particles
  // of the hit leaves within `reach` of i (symmetric: within max(reach, leaf H)). Both orders
  // are the tree-walk order, so the sums do not depend on the source.
  template <class F>
  void for_each_candidate(std::uint32_t i, double reach, WalkKind kind, const std::vector<LeafHit>& hits,
                          bool from_list, F&& f) const {
    const Vec3 xi = positions_[i];
    if (from_list) {
      for (const auto j : lists_.of(i)) f(j, box_.nearest(xi - positions_[j]));
      return;
    }
    for (const auto& hit : hits) {
      const double R = kind == WalkKind::symmetric ? std::max(reach, hit.H_max) : reach;
      if (hit.distance2(xi) >= R * R) continue;
      for (auto j = hit.begin; j < hit.end; ++j)
        if (j != i) f(j, separation(xi, positions_[j], hit));
    }
  }

  // All j != i within `radius` of particle i, in tree-walk order. `leaf_hits` is the walk of
  // i's leaf (nullptr when the h solve asks beyond it): i's list serves if it covers the radius,
  // else the leaf's walk, else a walk for i alone into `own_hits`.
  void gather(std::uint32_t i, double radius, const std::vector<LeafHit>* leaf_hits, std::vector<LeafHit>& own_hits,
              NeighbourList& list) const {
    list.clear();
    const bool from_list = lists_in_use_ && lists_.covers(i, radius, list_drift_);
    const auto* hits = leaf_hits ? leaf_hits : &own_hits;
    if (!from_list && (lists_in_use_ || !leaf_hits)) {
      tree_.walk(positions_[i], positions_[i], radius, WalkKind::gather, own_hits);
      hits = &own_hits;
    }
    // Room for every candidate first, then a local count: the entries are written without a
    // size kept in memory between them. (The h solve sets the kernel values of every entry.)
    std::size_t bound = 0;
    if (from_list)
      bound = lists_.of(i).size();
    else
      for (const auto& hit : *hits) bound += hit.end - hit.begin;
    NeighbourEntry* out = list.room(bound);
    std::size_t n = 0;
    const double radius2 = radius * radius;
    for_each_candidate(i, radius, WalkKind::gather, *hits, from_list, [&](std::uint32_t j, const Vec3& dx) {
      const double r2 = norm2(dx);
      NeighbourEntry& e = out[n];
      e.j = j;
      e.dx = dx;
      e.r = std::sqrt(r2);
      n += r2 < radius2 ? 1 : 0;
    });
    list.keep(n);
  }

  // ---- density and h (docs/physics.md 1.4, 1.5) -------------------------------------------------
  void density_stage() {
    choose_neighbour_source(1.0);
    const auto start = omp_get_wtime();
    std::atomic<std::uint64_t> failed_id{0};
    std::uint64_t pairs = 0, iterations = 0;
    if constexpr (S::has_gradient_loop) {
      gradient_neighbours_.resize(omp_get_max_threads());
      neighbour_span_.resize(parts_.size());
    }
#pragma omp parallel reduction(+ : pairs, iterations)
    {
      std::vector<LeafHit> hits, own_hits;
      NeighbourList list;
      if constexpr (S::has_gradient_loop) gradient_neighbours_[omp_get_thread_num()].clear();
#pragma omp for schedule(dynamic, 1)
      for (std::size_t l = 0; l < active_leaves_.size(); ++l) {
        const TreeNode& node = walk_active_leaf(l, WalkKind::gather, search_margin, hits);
        for (auto i = node.begin; i < node.end; ++i) {
          Part& p = parts_[i];
          if (!is_active(p)) continue;
          // Within the list's reach (at least H, as the lists are in use), so that the lists serve
          // while H changes less than the reach allows.
          double gathered = search_margin * supports_[i];
          if (lists_in_use_) gathered = std::min(gathered, lists_.reach(i, list_drift_));
          gather(i, gathered, &hits, own_hits, list);
          auto ensure_radius = [&](double H) {
            if (H <= gathered) return;
            gathered = search_margin * H;
            gather(i, gathered, nullptr, own_hits, list);
          };
          const auto result = solve_smoothing_length<K>(p.h, list, config_.h_solver, ensure_radius);
          if (!result.converged) failed_id = p.id;
          iterations += result.iterations;
          p.h = result.h;
          pairs += accumulate_density(p, list, {result.n, result.dn_dh, result.at_h_max});
          // GIZMO (docs/physics.md 2.5): while cond(E) > 100 and w_corr > 0.5, w_corr *= 0.9 and solve
          // again with n multiplied by w_corr (w_corr is 1 at the first solve: reset at every kick).
          if constexpr (requires { S::reduce_w_corr(p); })
            while (S::reduce_w_corr(p)) {
              const auto again = solve_smoothing_length<K>(p.h, list, config_.h_solver, ensure_radius,
                                                           S::smoothing_length_correction(p));
              if (!again.converged) failed_id = p.id;
              iterations += again.iterations;
              p.h = again.h;
              pairs += accumulate_density(p, list, {again.n, again.dn_dh, again.at_h_max});
            }
          if constexpr (S::has_gradient_loop) keep_neighbours(i, list);
        }
      }
    }
    if (failed_id)
      throw NumericalError("h solver: particle " + std::to_string(failed_id.load()) + " did not converge in " +
                           std::to_string(config_.h_solver.max_iterations) + " iterations at t = " + number(time()));
    summary_.density_pairs += pairs;
    summary_.h_iterations += iterations;
    phase("density") += omp_get_wtime() - start;
  }

  // The gradient loop runs on the same neighbours (nothing moves and h is fixed in between), so
  // the density loop keeps their indices instead of walking the tree again.
  void keep_neighbours(std::uint32_t i, const NeighbourList& list) {
    const int thread = omp_get_thread_num();
    auto& buffer = gradient_neighbours_[thread];
    const auto offset = static_cast<std::uint32_t>(buffer.size());
    buffer.resize(offset + list.size());
    std::uint32_t count = 0;
    for (const auto& e : list) {  // without a branch: W > 0 is a coin toss near the support
      buffer[offset + count] = e.j;
      count += e.W.w > 0.0 ? 1 : 0;
    }
    buffer.resize(offset + count);
    neighbour_span_[i] = {static_cast<std::uint32_t>(thread), offset, count};
  }

  // The scheme's density sums at the solved h, from the kernel values the solve left in `list`.
  std::uint64_t accumulate_density(Part& p, const NeighbourList& list, const DensityContext& ctx) {
    const double h_inv = 1.0 / p.h;
    S::density_reset(p);
    const double w0 = kernels::self_value<K>(h_inv);
    S::density_self(p, w0, -3.0 * w0 * h_inv);
    thread_local std::vector<const NeighbourEntry*> inside;  // the entries within H, found without a branch
    inside.resize(list.size());
    std::size_t pairs = 0;
    for (const auto& e : list) {
      inside[pairs] = &e;
      pairs += e.W.w == 0.0 ? 0 : 1;
    }
    for (std::size_t k = 0; k < pairs; ++k) {
      const NeighbourEntry& e = *inside[k];
      S::density_pair(p, parts_[e.j], DensityPair{e.dx, e.r, e.W});
    }
    S::density_finish(p, ctx);
    return pairs;
  }

  // ---- gradient (ANARCHY, GIZMO) and force ---------------------------------------------------
  void force_stage() {
    refit_tree(true);  // supports changed in the h solve
    choose_neighbour_source(1.0);
    if constexpr (S::has_gradient_loop) gradient_stage();
    const auto start = omp_get_wtime();
    const double dt_factor = timeline_.time_base();
#pragma omp parallel for schedule(static)
    for (std::size_t l = 0; l < active_leaves_.size(); ++l) {
      const TreeNode& node = tree_.nodes()[active_leaves_[l]];
      for (auto i = node.begin; i < node.end; ++i)
        if (is_active(parts_[i])) S::prepare_force(parts_[i], params_, dt_factor * bin_step(parts_[i].time_bin));
    }
    std::uint64_t pairs = 0;
    if constexpr (symmetric_force) {
      pairs = symmetric_force_stage();
    } else {
#pragma omp parallel reduction(+ : pairs)
      {
        std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 1)
        for (std::size_t l = 0; l < active_leaves_.size(); ++l) {
          const TreeNode& node = walk_active_leaf(l, WalkKind::symmetric, 1.0, hits);
          for (auto i = node.begin; i < node.end; ++i)
            if (is_active(parts_[i])) pairs += force_particle(i, hits);
        }
      }
    }
    summary_.force_pairs += pairs;
    phase("force") += omp_get_wtime() - start;
    if (gravity_) {
      const auto gravity_start = omp_get_wtime();
      gravity_->compute(parts_, [this](const Part& p) { return is_active(p); });
      phase("gravity") += omp_get_wtime() - gravity_start;
    }
  }

  std::uint64_t force_particle(std::uint32_t i, const std::vector<LeafHit>& hits) {
    Part& pi = parts_[i];
    S::force_reset(pi);
    const double hi_inv = 1.0 / pi.h;
    const double Hi2 = supports_[i] * supports_[i];
    const auto pairs = for_each_force_partner(i, hits, skip_none, [&](std::uint32_t j, const Vec3& dx, double r2) {
      const Part& pj = parts_[j];
      S::force_pair(pi, pj, force_pair_geometry<K>(dx, r2, hi_inv, Hi2, 1.0 / pj.h), params_);
    });
    S::end_force(pi);
    return pairs;
  }

  // Calls visit(j, dx, r2) for every force partner j of particle i (r_ij < max(H_i, H_j)) that
  // `skip(j, state)` does not leave to another particle, in tree-walk order; then sets i's
  // neighbour-bin extrema (over every partner, skipped or not) for the limiter. Returns the number
  // of partners. `hits` is the symmetric walk of i's leaf unless the lists are in use (they then
  // cover every partner: choose_neighbour_source(1.0) ran after the last h change).
  struct Partner {
    std::uint32_t j;
    Vec3 dx;
    double r2;
  };
  static constexpr auto skip_none = [](std::uint32_t, const auto&) { return false; };
  template <class Skip, class Visit>
  std::uint64_t for_each_force_partner(std::uint32_t i, const std::vector<LeafHit>& hits, Skip&& skip, Visit&& visit) {
    constexpr TimeBin no_bin = std::numeric_limits<TimeBin>::max();
    TimeBin min_bin = no_bin, max_bin = 0;
    const double Hi = supports_[i];
    const double Hi2 = Hi * Hi;
    // The partners first, without a branch per candidate (about half the candidates are
    // partners, so a branch would be mispredicted about every other time); then the visits. The
    // symmetric loop leaves about half of the partners to them, dropped without a branch too.
    thread_local std::vector<Partner> partners;
    std::size_t n = 0;
    for_each_candidate(i, Hi, WalkKind::symmetric, hits, lists_in_use_, [&](std::uint32_t j, const Vec3& dx) {
      if (n == partners.size()) partners.resize(2 * n + 64);
      const double r2 = norm2(dx);
      const double Hj = supports_[j];
      partners[n] = {j, dx, r2};
      n += static_cast<std::size_t>((r2 < Hi2) | (r2 < Hj * Hj));
    });
    auto extend_bins = [&](TimeBin bin) {
      min_bin = std::min(min_bin, bin > 0 ? bin : no_bin);
      max_bin = std::max(max_bin, bin);
    };
    if constexpr (std::is_same_v<std::decay_t<Skip>, std::decay_t<decltype(skip_none)>>) {
      for (std::size_t k = 0; k < n; ++k) {
        visit(partners[k].j, partners[k].dx, partners[k].r2);
        extend_bins(partners_[partners[k].j].bin);
      }
    } else {
      thread_local std::vector<std::uint32_t> kept;
      kept.resize(n);
      std::size_t count = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t j = partners[k].j;
        const PartnerState& state = partners_[j];
        extend_bins(state.bin);
        kept[count] = static_cast<std::uint32_t>(k);
        count += static_cast<std::size_t>(!skip(j, state));
      }
      for (std::size_t c = 0; c < count; ++c) {
        const Partner& p = partners[kept[c]];
        visit(p.j, p.dx, p.r2);
      }
    }
    Part& pi = parts_[i];
    pi.min_ngb_bin = min_bin == no_bin ? 0 : min_bin;
    pi.max_ngb_bin = max_bin;
    return n;
  }

  // Schemes whose pair force is antisymmetric and costly (GIZMO's Riemann flux) evaluate each
  // pair of active particles once; see sim/simulation_symmetric_force.hpp.
  static constexpr bool symmetric_force = requires { typename S::PairShare; };
  std::uint64_t symmetric_force_stage();
  template <class Share>
  std::uint64_t symmetric_force_particle(std::uint32_t i, const std::vector<LeafHit>& hits, std::vector<Share>& shares,
                                         std::uint32_t& lowest, std::uint32_t& highest);

  void gradient_stage() {
    if constexpr (S::has_gradient_loop) {
      const auto start = omp_get_wtime();
      gradient_sources_.resize(parts_.size());
#pragma omp parallel
      {
#pragma omp for schedule(static)
        for (std::size_t j = 0; j < parts_.size(); ++j) gradient_sources_[j] = S::gradient_source(parts_[j]);
        GatherColumns columns;
#pragma omp for schedule(dynamic, 1)
        for (std::size_t l = 0; l < active_leaves_.size(); ++l) {
          const TreeNode& node = tree_.nodes()[active_leaves_[l]];
          for (auto i = node.begin; i < node.end; ++i) {
            Part& pi = parts_[i];
            if (!is_active(pi)) continue;
            const double h_inv = 1.0 / pi.h;
            auto sums = S::gradient_begin(pi);
            const auto span = neighbour_span_[i];
            const auto* neighbours = gradient_neighbours_[span.thread].data() + span.offset;
            for (std::uint32_t start = 0; start < span.count; start += GatherColumns::capacity) {
              const int m = static_cast<int>(std::min<std::uint32_t>(GatherColumns::capacity, span.count - start));
              columns.fill<K>(box_, positions_.data(), positions_[i], neighbours + start, m, h_inv);
              for (int k = 0; k < m; ++k)
                S::gradient_pair(sums, pi, gradient_sources_[neighbours[start + k]], columns.pair(k));
            }
            S::gradient_finish(pi, sums);
          }
        }
      }
      phase("gradient") += omp_get_wtime() - start;
    }
  }

  // ---- time steps, limiter, kicks (docs/physics.md 3.1-3.5) ---------------------------------------
  void finish_step() {
    const auto start = omp_get_wtime();
    const double tb = timeline_.time_base();
    const auto& active = active_;
    const auto n = static_cast<std::int64_t>(active.size());
    const double health_start = omp_get_wtime();
    check_health(active);
    phase("health") += omp_get_wtime() - health_start;
    // Kick2 closes the step now ending, then the predicted values restart from the kicked ones.
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) {
      Part& p = parts_[active[k]];
      kick(p, 0.5 * bin_step(p.time_bin) * tb);
      S::reset_predicted(p);
    }
    if (finished()) {
      phase("kick_drift") += omp_get_wtime() - start;
      return;
    }
    // The first particle (in active order) whose step is too small is the one reported.
    std::int64_t first_small = n;
    TimeBin global_bin = max_time_bin;
#pragma omp parallel for schedule(static) reduction(min : first_small, global_bin)
    for (std::int64_t k = 0; k < n; ++k) {
      Part& p = parts_[active[k]];
      const double dt = candidate_timestep(p);
      if (dt < config_.dt_min || bin_for_ticks(static_cast<IntegerTime>(dt / tb)) < 1) {
        first_small = std::min(first_small, k);
        continue;
      }
      p.time_bin = new_bin(p, dt);
      p.ti_begin = ti_current_;
      global_bin = std::min(global_bin, p.time_bin);
    }
    if (first_small < n) {
      const Part& p = parts_[active[first_small]];
      throw NumericalError("time step: particle " + std::to_string(p.id) + " needs dt = " +
                           number(candidate_timestep(p)) + " below dt_min = " + number(config_.dt_min) +
                           " at t = " + number(time()));
    }
    std::vector<std::uint32_t> woken;
    if (config_.global_timestep)
      for (auto& p : parts_) p.time_bin = global_bin;
    else if (config_.timestep_limiter)
      woken = wake_up_neighbours(active);
    // Kick1 opens the new step of the active particles (woken mid-step ones were kicked already).
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) kick(parts_[active[k]], 0.5 * bin_step(parts_[active[k]].time_bin) * tb);
    // Bins changed only in the leaves of the active and woken particles.
    if (config_.global_timestep) {
      for (const auto leaf : tree_.leaves()) update_leaf_min_bin(leaf);
    } else {
      for (const auto leaf : active_leaves_) update_leaf_min_bin(leaf);
      for (const auto i : woken) update_leaf_min_bin(leaf_of_[i]);
    }
    phase("kick_drift") += omp_get_wtime() - start;
  }

  double candidate_timestep(const Part& p) const {
    double dt = S::timestep(p, params_, config_.cfl, K::gamma);
    if (p.dh_dt != 0) dt = std::min(dt, std::abs(log_volume_change_ / 3.0 * p.h / p.dh_dt));
    if (gravity_) dt = std::min(dt, gravity_->timestep(p));
    return std::min(dt, config_.dt_max);
  }

  TimeBin new_bin(const Part& p, double dt) const {
    TimeBin bin = bin_for_ticks(static_cast<IntegerTime>(dt / timeline_.time_base()));
    if (config_.timestep_limiter && p.min_ngb_bin > 0) bin = std::min<TimeBin>(bin, p.min_ngb_bin + 2);
    if (p.time_bin > 0) {
      bin = std::min<TimeBin>(bin, p.time_bin + 1);
      if (bin > p.time_bin && ti_current_ % bin_step(bin) != 0) bin = p.time_bin;
    }
    return bin;
  }

  // Limiter (b): neighbours more than two bins above a particle starting a step are woken.
  // Only particles whose force partners sat that high can need it; they are walked per leaf.
  // Returns the woken particles.
  std::vector<std::uint32_t> wake_up_neighbours(const std::vector<std::uint32_t>& active) {
    std::vector<std::uint32_t> candidates, woken;
    for (const auto i : active)
      if (parts_[i].max_ngb_bin + 1 > parts_[i].time_bin + 2) candidates.push_back(i);
    if (candidates.empty()) return woken;
    // Candidates come in tree order (active is built leaf by leaf): group runs of one leaf.
    std::vector<std::size_t> group_begin;
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (k == 0 || leaf_of_[candidates[k]] != leaf_of_[candidates[k - 1]]) group_begin.push_back(k);
    group_begin.push_back(candidates.size());
#pragma omp parallel
    {
      std::vector<LeafHit> hits;
      std::vector<std::uint32_t> marked;
#pragma omp for schedule(dynamic, 1) nowait
      for (std::size_t g = 0; g < group_begin.size() - 1; ++g) {
        constexpr double inf = std::numeric_limits<double>::infinity();
        Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
        double H_max = 0;
        for (std::size_t k = group_begin[g]; k < group_begin[g + 1]; ++k) {
          const Vec3& x = positions_[candidates[k]];
          for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
          H_max = std::max(H_max, supports_[candidates[k]]);
        }
        tree_.walk(lo, hi, H_max, WalkKind::gather, hits);
        for (std::size_t k = group_begin[g]; k < group_begin[g + 1]; ++k) {
          const Part& pi = parts_[candidates[k]];
          const Vec3& xi = positions_[candidates[k]];
          const double H = supports_[candidates[k]];
          for (const auto& hit : hits) {
            if (hit.distance2(xi) >= H * H) continue;
            for (auto j = hit.begin; j < hit.end; ++j) {
              Part& pj = parts_[j];
              if (pj.time_bin <= pi.time_bin + 2 || norm2(separation(xi, positions_[j], hit)) >= H * H) continue;
              std::atomic_ref<int> wake(pj.wake_bin);
              int current = wake.load();
              while ((current == 0 || pi.time_bin < current) && !wake.compare_exchange_weak(current, pi.time_bin)) {
              }
              if (current == 0) marked.push_back(j);  // this thread set the first mark
            }
          }
        }
      }
#pragma omp critical
      woken.insert(woken.end(), marked.begin(), marked.end());
    }
    std::sort(woken.begin(), woken.end());  // the order threads marked them in is not fixed
    const double tb = timeline_.time_base();
    for (const auto j : woken) {
      Part& p = parts_[j];
      last_good_.emplace_back(j, p);
      const auto bin = static_cast<TimeBin>(p.wake_bin + 2);
      p.wake_bin = 0;
      if (bin >= p.time_bin) continue;
      if (p.ti_begin == ti_current_) {
        p.time_bin = bin;
        continue;
      }
      // Mid-step: undo kick1, kick up to the start of the new, shorter step containing now.
      const IntegerTime old_step = bin_step(p.time_bin), step = bin_step(bin);
      const IntegerTime k = (ti_current_ - p.ti_begin) / step + 1;
      const IntegerTime new_begin = p.ti_begin + (k - 1) * step;
      kick(p, -0.5 * old_step * tb);
      kick(p, (new_begin - p.ti_begin) * tb);
      p.time_bin = bin;
      p.ti_begin = new_begin;
      // Kick1 of the new step: mid-way through it if it began before now, else the normal one.
      kick(p, 0.5 * step * tb);
    }
    return woken;
  }

  void kick(Part& p, double dt) {
    if (dt == 0) return;
    S::kick(p, dt);
    if (dt > 0 && config_.damping_time > 0) {
      // Damped relaxation (glass making): a long damping time erases the lattice, a short final
      // quench removes the residual motion.
      const bool quench = config_.quench_damping_time > 0 && time() >= config_.quench_start_time;
      const double factor = std::exp(-dt / (quench ? config_.quench_damping_time : config_.damping_time));
      if constexpr (requires { S::damp(p, factor); })
        S::damp(p, factor);  // schemes that evolve momentum damp it
      else
        p.v_full *= factor;
    }
  }

  void drift_all(IntegerTime ti) {
    if (ti == ti_drift_) return;
    const auto start = omp_get_wtime();
    const double dt = timeline_.duration(ti - ti_drift_);
    bool moved = false;
    double speed2 = 0;
#pragma omp parallel for schedule(static) reduction(|| : moved) reduction(max : speed2)
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      Part& p = parts_[i];
      p.x += p.v_full * dt;
      S::drift(p, dt);
      box_.wrap(p.x);
      moved = moved || norm2(box_.nearest(p.x - x_at_build_[i])) > rebuild_distance2_;
      speed2 = std::max(speed2, norm2(p.v_full));
    }
    list_drift_ += std::sqrt(speed2) * dt;
    needs_rebuild_ = needs_rebuild_ || moved;
    ti_drift_ = ti;
    phase("kick_drift") += omp_get_wtime() - start;
  }

  // ---- health checks (issue 8; docs/physics.md pitfalls) ------------------------------------------
  // Every active particle against every check; the first failing check is reported with the ids
  // of (up to 8 of) the particles that fail it.
  void check_health(const std::vector<std::uint32_t>& active);
  static bool is_vacuum(const Part& p) {
    if constexpr (requires { S::is_vacuum(p); })
      return S::is_vacuum(p);
    else
      return false;
  }

  // ---- outputs ----------------------------------------------------------------------------
  void build_output_schedule() {
    std::vector<double> times = config_.output_list;
    if (config_.output_delta_time > 0)
      for (double t = config_.time_begin; t < config_.time_end; t += config_.output_delta_time) times.push_back(t);
    for (double t : times)
      if (t < config_.time_end) output_ticks_.push_back(timeline_.ticks_at(t));
    std::sort(output_ticks_.begin(), output_ticks_.end());
    output_ticks_.erase(std::unique(output_ticks_.begin(), output_ticks_.end()), output_ticks_.end());
  }

  // Snapshots due at or before `ti_next` (not the end, which step() writes once synchronised).
  void write_due_outputs(IntegerTime ti_next) {
    while (next_output_ < output_ticks_.size() && output_ticks_[next_output_] <= ti_next) {
      drift_all(output_ticks_[next_output_]);
      write_snapshot(timeline_.time(output_ticks_[next_output_]));
      ++next_output_;
    }
  }

  void write_snapshot(double t) {
    char name[32];
    std::snprintf(name, sizeof name, "_%04d.hdf5", snapshot_count_++);
    const std::string file = config_.snapshot_basename + name;
    snapshot_time_ = t;
    write_snapshot_file(config_.output_dir + "/" + file, t);
    summary_.snapshots.push_back(file);
  }

  void write_snapshot_file(const std::string& path, double t) {
    const auto start = omp_get_wtime();
    SnapshotData data;
    data.time = t;
    data.box = box_;
    data.scheme = std::string(S::name);
    data.scheme_description = std::string(S::description);
    data.kernel = std::string(K::name);
    data.git_commit = ARENA_GIT_COMMIT;
    data.eta = config_.h_solver.eta;
    data.kernel_gamma = K::gamma;
    data.neighbours = kernels::neighbour_number<K>(config_.h_solver.eta);
    data.cfl = config_.cfl;
    data.parameters = parameters_;
    const std::size_t n = parts_.size();
    data.ids.resize(n);
    for (std::size_t i = 0; i < n; ++i) data.ids[i] = parts_[i].id;
    auto add = [&](const OutputField<Part>& field) {
      SnapshotData::Field out{field.name, field.description, field.units, field.components, {}};
      out.values.resize(n * field.components);
      for (std::size_t i = 0; i < n; ++i) field.get(parts_[i], &out.values[i * field.components]);
      data.fields.push_back(std::move(out));
    };
    add({"Coordinates", "Co-moving positions of the particles", units::length, 3,
         [](const Part& p, double* o) { o[0] = p.x.x, o[1] = p.x.y, o[2] = p.x.z; }});
    add({"Velocities", "Peculiar velocities of the particles", units::velocity, 3,
         [](const Part& p, double* o) { o[0] = p.v.x, o[1] = p.v.y, o[2] = p.v.z; }});
    add({"Masses", "Masses of the particles", units::mass, 1, [](const Part& p, double* o) { o[0] = p.m; }});
    add({"SmoothingLengths", "Co-moving smoothing lengths (FWHM of the kernel) of the particles", units::length, 1,
         [](const Part& p, double* o) { o[0] = p.h; }});
    add({"InternalEnergies", "Co-moving thermal energies per unit mass of the particles", units::specific_energy, 1,
         [](const Part& p, double* o) { o[0] = S::internal_energy(p); }});
    add({"Densities", "Co-moving mass densities of the particles", units::density, 1,
         [](const Part& p, double* o) { o[0] = p.rho; }});
    add({"Pressures", "Co-moving pressures of the particles", units::pressure, 1,
         [](const Part& p, double* o) { o[0] = S::pressure(p); }});
    add({"TimeBins", "Time bins of the particles", units::none, 1,
         [](const Part& p, double* o) { o[0] = p.time_bin; }});
    for (const auto& field : S::output_fields()) add(field);
    if (gravity_) {
      add({"Potentials", "Gravitational potentials of the particles", {0, 2, -2}, 1, [](const Part& p, double* o) {
             o[0] = p.potential;
           }});
      add({"GravityAccelerations", "Gravitational accelerations of the particles", units::acceleration, 3,
           [](const Part& p, double* o) { o[0] = p.a_grav.x, o[1] = p.a_grav.y, o[2] = p.a_grav.z; }});
    }
    arena::write_snapshot(path, data);
    phase("io") += omp_get_wtime() - start;
  }

  // ---- statistics -------------------------------------------------------------------------
  bool conservation_checked() const {
    return config_.max_energy_drift > 0 || config_.max_mass_drift > 0 || config_.max_momentum_drift > 0;
  }

  void record_statistics(bool force) {
    const double t = time();
    const bool row = force || (config_.statistics_delta_time > 0 && t >= next_statistics_time_);
    if (!row) {  // between rows, only the drift bounds need the totals
      if (have_initial_totals_ && conservation_checked()) check_conservation(totals_now(), t);
      return;
    }
    if (config_.statistics_delta_time > 0)
      while (next_statistics_time_ <= t) next_statistics_time_ += config_.statistics_delta_time;
    Totals totals = totals_now();
    totals.step = summary_.steps;
    totals.time = t;
    totals.dt = t - previous_step_time_;
    previous_step_time_ = t;
    totals.active = active_count_;
    statistics_.write(totals);
    if (!have_initial_totals_) {
      initial_totals_ = totals;
      have_initial_totals_ = true;
    } else {
      check_conservation(totals, t);
    }
  }

  Totals totals_now() const {
    Totals totals;
    for (const auto& p : parts_) {
      totals.mass += p.m;
      totals.momentum += p.m * p.v;
      totals.momentum_scale += p.m * norm(p.v);
      totals.kinetic += 0.5 * p.m * norm2(p.v);
      totals.thermal += p.m * S::internal_energy(p);
      totals.potential += 0.5 * p.m * p.potential;
    }
    return totals;
  }

  void check_conservation(const Totals& totals, double t) const;

  void log_progress() {
    const auto now = clock::now();
    if (!finished() && now - last_log_ < std::chrono::seconds(1)) return;
    last_log_ = now;
    const double fraction = static_cast<double>(ti_current_) / static_cast<double>(max_ticks);
    const double wall = std::chrono::duration<double>(now - run_start_).count();
    spdlog::info("step {:6d}  t = {:.6g}  active {:7d}  wall {:7.2f} s  {:5.1f} %  ETA {:.0f} s", summary_.steps,
                 time(), active_count_, wall, 100 * fraction, fraction > 0 ? wall * (1 - fraction) / fraction : 0.0);
  }

  void finish_summary(clock::time_point start) {
    summary_.wall_seconds = wall_before_ + std::chrono::duration<double>(clock::now() - start).count();
    summary_.pair_interactions = summary_.density_pairs + summary_.force_pairs;
    summary_.peak_memory_mb = peak_memory_mb();
    summary_.time_reached = time();
  }

  double& phase(const char* name) { return summary_.phases[name]; }

  RunConfig config_;
  double log_volume_change_ = std::log(config_.max_volume_change);
  typename S::Params params_;
  std::map<std::string, std::string> parameters_;
  Box box_;
  Timeline timeline_;
  std::vector<Part> parts_;
  NeighbourTree tree_;
  std::vector<Vec3> positions_, x_at_build_;
  std::vector<double> supports_;
  struct PartnerState {
    IntegerTime end;  // end of the current step
    double h_inv;
    TimeBin bin;
  };
  std::vector<PartnerState> partners_;  // per particle, from refit_tree: valid in the force stage
  // per particle, what the gradient loop reads of a neighbour: filled as that loop starts
  std::vector<GradientSourceOf<S>> gradient_sources_;
  // per particle, what the symmetric force loop reads of a partner: filled as that loop starts
  std::vector<ForceSourceOf<S>> force_sources_;
  NeighbourLists lists_;
  double list_drift_ = 0;      // bound on any particle's displacement since the lists' build
  bool lists_valid_ = false;   // built for the current tree order
  bool lists_in_use_ = false;  // this loop's candidates come from the lists
  std::vector<std::int32_t> leaf_of_;
  std::vector<TimeBin> leaf_min_bin_;  // per node index; meaningful for leaves
  struct NeighbourSpan {
    std::uint32_t thread = 0, offset = 0, count = 0;
  };
  std::vector<std::vector<std::uint32_t>> gradient_neighbours_;  // per thread, from the density loop
  std::vector<NeighbourSpan> neighbour_span_;                    // per particle
  // Per work block, the shares its pairs left for partners (sim/simulation_symmetric_force.hpp).
  typename SharesOf<S>::type shares_;
  double rebuild_distance2_ = 0;
  bool needs_rebuild_ = true;
  std::vector<std::int32_t> active_leaves_;
  std::vector<std::uint32_t> active_;  // the active particles, leaf by leaf (collect_active)
  std::size_t active_count_ = 0;
  IntegerTime ti_current_ = 0, ti_drift_ = 0;
  std::vector<IntegerTime> output_ticks_;
  std::size_t next_output_ = 0;
  int snapshot_count_ = 0;
  double snapshot_time_ = 0;
  double next_statistics_time_ = 0;
  double previous_step_time_ = 0;
  StatisticsFile statistics_;
  Totals initial_totals_;
  bool have_initial_totals_ = false;
  std::optional<GravityStage> gravity_;
  RunSummary summary_;
  clock::time_point run_start_ = clock::now(), last_log_ = clock::now(), last_restart_ = clock::now();
  std::vector<std::pair<std::uint32_t, Part>> last_good_;  // state at the start of the step (see remember_active)
  bool resumed_ = false;
  double wall_before_ = 0;  // wall seconds of the run before its restart
  long statistics_offset_ = 0;
};

}  // namespace arena

#include "sim/simulation_health.hpp"
#include "sim/simulation_restart.hpp"
#include "sim/simulation_symmetric_force.hpp"
