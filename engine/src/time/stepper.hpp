#pragma once
// Stepper<S, K>: the individual time steps of docs/physics.md 3.1-3.7. It owns the integer
// timeline, each leaf's smallest bin and largest speed, every particle's bin beside the particles
// (bins()), and who is active; it kicks, drifts (the leaves it is given, from each leaf's own
// tick), chooses the next bins and applies the limiter. The particles and the tree are the
// caller's.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/box.hpp"
#include "core/errors.hpp"
#include "diagnostics/format_number.hpp"
#include "hydro/scheme_concept.hpp"
#include "neighbours/tree.hpp"
#include "restart/restart_file.hpp"
#include "sim/run_config.hpp"
#include "time/timeline.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
class Stepper {
 public:
  using Part = typename S::Part;

  explicit Stepper(const RunConfig& config)
      : config_(config),
        timeline_{config.time_begin, config.time_end},
        log_volume_change_(std::log(config.max_volume_change)) {}

  const Timeline& timeline() const { return timeline_; }
  IntegerTime now() const { return ti_current_; }
  double time() const { return timeline_.time(ti_current_); }
  bool finished() const { return ti_current_ >= max_ticks; }

  bool is_active(const Part& p) const { return arena::end_of_step(p) == ti_current_; }
  // The active leaves, and the active particles in leaf order (collect_active).
  const std::vector<std::int32_t>& active_leaves() const { return active_leaves_; }
  const std::vector<std::uint32_t>& active() const { return active_; }
  std::size_t active_count() const { return active_count_; }
  // Every particle's time bin, by particle index: parts[i].time_bin after index_leaves and after
  // every open_steps. The limiter's search reads a neighbour's bin here, a byte, where the
  // particle's own field would load a line of a 400-byte particle for each neighbour it checks.
  const std::vector<TimeBin>& bins() const { return bins_; }

  // Per leaf its smallest time bin, per particle its bin: after every tree build (a new order).
  void index_leaves(const NeighbourTree& tree, const std::vector<Part>& parts) {
    bins_.resize(parts.size());
    wake_bins_.assign(parts.size(), 0);
    leaf_min_bin_.assign(tree.nodes().size(), 0);
    leaf_speed_.assign(tree.nodes().size(), 0.0);
    for (const auto leaf : tree.leaves()) {
      for (auto i = tree.nodes()[leaf].begin; i < tree.nodes()[leaf].end; ++i) bins_[i] = parts[i].time_bin;
      update_leaf_min_bin(tree, parts, leaf);
    }
    update_max_speed(tree);
  }

  // The next time any particle ends its step: the next multiple of the smallest step of a leaf.
  IntegerTime next_sync_time(const NeighbourTree& tree) const {
    IntegerTime next = max_ticks;
    for (const auto leaf : tree.leaves()) {
      const IntegerTime step = bin_step(leaf_min_bin_[leaf]);
      if (step > 0) next = std::min(next, (ti_current_ / step + 1) * step);
    }
    return next;
  }
  void advance_to(IntegerTime ti) { ti_current_ = ti; }

  // The active leaves, and the active particles in leaf order. Returns their number.
  std::size_t collect_active(const NeighbourTree& tree, const std::vector<Part>& parts) {
    active_leaves_.clear();
    active_.clear();
    for (const auto leaf : tree.leaves()) {
      if (!bin_active(leaf_min_bin_[leaf])) continue;
      const auto& node = tree.nodes()[leaf];
      const std::size_t before = active_.size();
      for (auto i = node.begin; i < node.end; ++i)
        if (is_active(parts[i])) active_.push_back(i);
      if (active_.size() > before) active_leaves_.push_back(leaf);
    }
    active_count_ = active_.size();
    return active_count_;
  }

  // Drifts the particles of `leaves` from their leaf's tick (search.leaf_tick) to tick ti; the
  // caller then tells the search. Returns whether any particle moved far from the tree's build
  // (search.moved_far), which asks for a new Morton order. A scheme whose drift also reads the
  // last step's interval (GIZMO's P, docs/physics.md 2.5) is given it: ti less the tick of the
  // drift before, the previous step's or snapshot's (every particle is drifted there when no
  // leaf is lazy, so then it equals each leaf's own interval).
  template <class Search>
  bool drift_leaves(std::vector<Part>& parts, const std::vector<std::int32_t>& leaves, IntegerTime ti,
                    const Search& search) {
    const auto& nodes = search.tree().nodes();
    const Box& box = search.box();
    if (ti != drift_tick_) previous_drift_tick_ = drift_tick_, drift_tick_ = ti;
    const double dt_last = timeline_.duration(ti - previous_drift_tick_);
    bool moved = false;
    const auto n = static_cast<std::int64_t>(leaves.size());
#pragma omp parallel for schedule(static) reduction(|| : moved) if (n > 64)
    for (std::int64_t k = 0; k < n; ++k) {
      const auto leaf = leaves[k];
      const IntegerTime from = search.leaf_tick(leaf);
      if (from == ti) continue;
      const double dt = timeline_.duration(ti - from);
      for (auto i = nodes[leaf].begin; i < nodes[leaf].end; ++i) {
        Part& p = parts[i];
        p.x += p.v_full * dt;
        if constexpr (requires { S::drift(p, dt, dt_last); })
          S::drift(p, dt, std::min(dt, dt_last));
        else
          S::drift(p, dt);
        box.wrap(p.x);
        moved = moved || search.moved_far(i, p.x);
      }
    }
    return moved;
  }
  // The largest |v_full| of any particle, and per leaf (node index): what bounds a stale leaf's
  // motion (v_full changes only in kicks, after which the kicked particles' leaves are updated).
  double max_speed() const { return max_speed_; }
  const std::vector<double>& leaf_speed() const { return leaf_speed_; }
  // How much a particle's H can grow within one of its steps: the step bounds |dh/dt| dt by
  // ln(max volume change) / 3 (candidate_timestep), the drift multiplies h by about exp of it.
  double h_growth() const { return std::exp(1.1 * log_volume_change_ / 3.0); }  // 10 % spare: h in dh/dt moves

  // Kick2 closes the step now ending for the active particles, then their predicted values
  // restart from the kicked ones.
  void close_steps(std::vector<Part>& parts) {
    const double tb = timeline_.time_base();
    const auto n = static_cast<std::int64_t>(active_.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) {
      Part& p = parts[active_[k]];
      kick(p, 0.5 * bin_step(p.time_bin) * tb);
      S::reset_predicted(p);
    }
  }

  // The new steps of the active particles: their bins (throws NumericalError when one needs a
  // step below dt_min), the limiter, kick1, each leaf's smallest bin. `remember(j, p)` sees every
  // particle the limiter wakes before it changes. `gravity` (may be null) bounds the steps too.
  template <class Search, class Gravity, class Remember>
  void open_steps(std::vector<Part>& parts, const typename S::Params& params, const Search& search,
                  const Gravity* gravity, Remember&& remember) {
    const double tb = timeline_.time_base();
    const auto& active = active_;
    const auto n = static_cast<std::int64_t>(active.size());
    // The first particle (in active order) whose step is too small is the one reported.
    std::int64_t first_small = n;
    TimeBin global_bin = max_time_bin;
#pragma omp parallel for schedule(static) reduction(min : first_small, global_bin)
    for (std::int64_t k = 0; k < n; ++k) {
      Part& p = parts[active[k]];
      const double dt = candidate_timestep(p, params, gravity);
      if (dt < config_.dt_min || bin_for_ticks(static_cast<IntegerTime>(dt / tb)) < 1) {
        first_small = std::min(first_small, k);
        continue;
      }
      p.time_bin = bins_[active[k]] = new_bin(p, dt);
      p.ti_begin = ti_current_;
      global_bin = std::min(global_bin, p.time_bin);
    }
    if (first_small < n) {
      const Part& p = parts[active[first_small]];
      throw NumericalError("time step: particle " + std::to_string(p.id) +
                           " needs dt = " + format_number(candidate_timestep(p, params, gravity)) +
                           " below dt_min = " + format_number(config_.dt_min) + " at t = " + format_number(time()));
    }
    std::vector<std::uint32_t> woken;
    if (config_.global_timestep) {
      for (auto& p : parts) p.time_bin = global_bin;
      std::fill(bins_.begin(), bins_.end(), global_bin);
    } else if (config_.timestep_limiter)
      woken = wake_up_neighbours(parts, search, global_bin, remember);
      // Kick1 opens the new step of the active particles (woken mid-step ones were kicked already).
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) kick(parts[active[k]], 0.5 * bin_step(parts[active[k]].time_bin) * tb);
    // Bins changed only in the leaves of the active and woken particles.
    const NeighbourTree& tree = search.tree();
    if (config_.global_timestep) {
      for (const auto leaf : tree.leaves()) update_leaf_min_bin(tree, parts, leaf);
    } else {
      for (const auto leaf : active_leaves_) update_leaf_min_bin(tree, parts, leaf);
      for (const auto i : woken) update_leaf_min_bin(tree, parts, search.leaf_of(i));
    }
    update_max_speed(tree);
  }

  // ---- restart --------------------------------------------------------------------------------
  void save(RestartWriter& out) const {
    out.put(ti_current_), out.put<std::uint64_t>(active_count_);
    out.put(drift_tick_), out.put(previous_drift_tick_);
  }
  void restore(RestartReader& in) {
    ti_current_ = in.get<IntegerTime>();
    active_count_ = in.get<std::uint64_t>();
    drift_tick_ = in.get<IntegerTime>();
    previous_drift_tick_ = in.get<IntegerTime>();
  }

 private:
  // A particle of bin b is active exactly at the multiples of its step, so a leaf holds active
  // particles exactly when its smallest bin is active: most leaves are skipped without a scan.
  bool bin_active(TimeBin bin) const { return bin <= 0 || ti_current_ % bin_step(bin) == 0; }

  void update_leaf_min_bin(const NeighbourTree& tree, const std::vector<Part>& parts, std::int32_t leaf) {
    TimeBin min_bin = max_time_bin;
    double speed2 = 0;
    for (auto i = tree.nodes()[leaf].begin; i < tree.nodes()[leaf].end; ++i) {
      min_bin = std::min(min_bin, bins_[i]);
      speed2 = std::max(speed2, norm2(parts[i].v_full));
    }
    leaf_min_bin_[leaf] = min_bin;
    leaf_speed_[leaf] = std::sqrt(speed2);
  }
  void update_max_speed(const NeighbourTree& tree) {
    max_speed_ = 0;
    for (const auto leaf : tree.leaves()) max_speed_ = std::max(max_speed_, leaf_speed_[leaf]);
  }

  template <class Gravity>
  double candidate_timestep(const Part& p, const typename S::Params& params, const Gravity* gravity) const {
    double dt = S::timestep(p, params, config_.cfl, K::gamma);
    if (p.dh_dt != 0) dt = std::min(dt, std::abs(log_volume_change_ / 3.0 * p.h / p.dh_dt));
    if (gravity) dt = std::min(dt, gravity->timestep(p));
    return std::min(dt, config_.dt_max);
  }

  TimeBin new_bin(const Part& p, double dt) const {
    TimeBin bin = bin_for_ticks(static_cast<IntegerTime>(dt / timeline_.time_base()));
    if (config_.timestep_limiter && !config_.limiter_vsig_ratio && p.min_ngb_bin > 0)
      bin = std::min<TimeBin>(bin, p.min_ngb_bin + 2);
    if (p.time_bin > 0) {
      bin = std::min<TimeBin>(bin, p.time_bin + 1);
      if (bin > p.time_bin && ti_current_ % bin_step(bin) != 0) bin = p.time_bin;
    }
    return bin;
  }

  // Limiter (b): neighbours more than two bins above a particle starting a step are woken.
  // Only particles whose force partners sat that high can need it. Returns the woken particles.
  // A partner bin of 0 is one not yet assigned (the first step: new_bin never gives 0), and such
  // partners are all active now, so the largest new active bin bounds theirs.
  // With limiter_rule vsig_ratio (SWIFT@2019) every particle starting a step is a candidate, and it
  // wakes a neighbour whose v_sig it exceeds 4.1 times onto `smallest_bin`, the smallest new bin.
  template <class Search, class Remember>
  std::vector<std::uint32_t> wake_up_neighbours(std::vector<Part>& parts, const Search& search, TimeBin smallest_bin,
                                                Remember&& remember) {
    constexpr double max_v_sig_ratio = 4.1;  // SWIFT@2019 const_limiter_max_v_sig_ratio
    const bool vsig_ratio = config_.limiter_vsig_ratio;
    TimeBin active_max = 0;
    for (const auto i : active_) active_max = std::max(active_max, bins_[i]);
    std::vector<std::uint32_t> candidates;
    for (const auto i : active_) {
      const int ngb_bound = parts[i].max_ngb_bin > 0 ? parts[i].max_ngb_bin + 1 : active_max;
      if (vsig_ratio || ngb_bound > bins_[i] + 2) candidates.push_back(i);
    }
    if (candidates.empty()) return {};
    // Each candidate marks the smallest bin it asks of each neighbour above it (wake_bins_; bins
    // are >= 1, so 0 is no mark); the first mark collects it. The search reads the bins from
    // bins_, beside the particles: a neighbour's particle is loaded only for the v_sig rule's test.
    auto asked = [&](std::uint32_t i) { return vsig_ratio ? smallest_bin : static_cast<TimeBin>(bins_[i] + 2); };
    auto woken = search.collect_within_support(candidates, bins_, asked, [&](std::uint32_t i, std::uint32_t j) {
      if (vsig_ratio && !(parts[i].v_sig > max_v_sig_ratio * parts[j].v_sig)) return false;
      const TimeBin bin = asked(i);
      std::atomic_ref<TimeBin> wake(wake_bins_[j]);
      TimeBin current = wake.load();
      while ((current == 0 || bin < current) && !wake.compare_exchange_weak(current, bin)) {
      }
      return current == 0;  // this thread set the first mark
    });
    std::sort(woken.begin(), woken.end());  // the order threads marked them in is not fixed
    const double tb = timeline_.time_base();
    for (const auto j : woken) {
      Part& p = parts[j];
      remember(j, p);
      const TimeBin bin = wake_bins_[j];
      wake_bins_[j] = 0;
      if (bin >= p.time_bin) continue;
      bins_[j] = bin;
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

  void kick(Part& p, double dt) const {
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

  RunConfig config_;
  Timeline timeline_;
  double log_volume_change_;
  IntegerTime ti_current_ = 0;
  // The ticks of the last two drifts (drift_leaves): every step's, every snapshot's.
  IntegerTime drift_tick_ = 0, previous_drift_tick_ = 0;
  double max_speed_ = 0;
  std::vector<double> leaf_speed_;     // per node index; meaningful for leaves
  std::vector<TimeBin> leaf_min_bin_;  // per node index; meaningful for leaves
  std::vector<TimeBin> bins_;          // per particle: its time_bin (bins())
  std::vector<TimeBin> wake_bins_;     // per particle: the limiter's mark (0 = none) during open_steps
  std::vector<std::int32_t> active_leaves_;
  std::vector<std::uint32_t> active_;
  std::size_t active_count_ = 0;
};

}  // namespace arena
