#pragma once
// NeighbourSearch<Part, K>: who is near whom, for every loop of a step. It owns the tree over the
// particles (Morton-sorted at each build, refitted in between), the Verlet lists and the choice
// between them and tree walks, the gather of the density loop, the screening of force partners
// (from a dense per-particle state) and the limiter's search around particles. A particle type
// needs x, h, ti_begin, time_bin, min_ngb_bin and max_ngb_bin (core/particle.hpp).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/box.hpp"
#include "core/errors.hpp"
#include "core/vec3.hpp"
#include "diagnostics/run_summary.hpp"
#include "hydro/h_solver.hpp"
#include "kernels/kernels.hpp"
#include "neighbours/neighbour_lists.hpp"
#include "neighbours/permute.hpp"
#include "neighbours/tree.hpp"
#include "restart/restart_file.hpp"
#include "time/timeline.hpp"

namespace arena {

// What screening a force partner reads of it: the end of its step, 1/h, its bin.
struct PartnerState {
  IntegerTime end;
  double h_inv;
  TimeBin bin;
};

template <class Part, kernels::Kernel K>
class NeighbourSearch {
 public:
  static constexpr double search_margin = 1.15;  // density candidates gathered to 1.15 H

  // Verlet lists reach list_scale H at their build: what lies beyond the density gather is the
  // skin that particle motion and growing h use up before the lists must be rebuilt. Results do
  // not depend on it.
  NeighbourSearch(const Box& box, double list_scale) : box_(box), list_scale_(list_scale) {}

  const Box& box() const { return box_; }
  const NeighbourTree& tree() const { return tree_; }
  std::int32_t leaf_of(std::size_t i) const { return leaf_of_[i]; }
  const Vec3* positions() const { return positions_.data(); }
  const Vec3& position(std::size_t i) const { return positions_[i]; }
  double support(std::size_t i) const { return supports_[i]; }
  const PartnerState& partner(std::size_t j) const { return partners_[j]; }
  bool lists_in_use() const { return lists_in_use_; }
  // How many times the tree was built (a new Morton order each time) in this process.
  std::uint64_t builds() const { return builds_; }

  // ---- the tree -------------------------------------------------------------------------------
  // Sorts the particles into Morton order and builds the tree over them.
  void rebuild(std::vector<Part>& parts, RunSummary& summary) {
    const auto start = omp_get_wtime();
    const auto n = static_cast<std::int64_t>(parts.size());
    positions_.resize(parts.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) positions_[i] = parts[i].x;
    // In place: a sorted copy would be a fresh N-particle array per rebuild (zeroed and
    // page-faulted: most of a rebuild's time at 64^3) and a second copy of every particle at the
    // peak of memory.
    permute_in_place(parts, NeighbourTree::morton_order(positions_, box_));
    x_at_build_.resize(parts.size());
    supports_.resize(parts.size());
    std::vector<double> h(parts.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      x_at_build_[i] = positions_[i] = parts[i].x;
      supports_[i] = K::gamma * parts[i].h;
      h[i] = parts[i].h;
    }
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    rebuild_distance2_ = std::pow(0.25 * h[h.size() / 2], 2);
    tree_.build(positions_, supports_, box_);
    index_leaves();
    leaf_tick_.assign(tree_.nodes().size(), now_);
    current_leaves_ = tree_.leaves();
    all_current_ = true;
    needs_rebuild_ = false;
    lists_valid_ = false;  // particle indices changed
    ++summary.tree_rebuilds;
    ++builds_;
    summary.phases["tree"] += omp_get_wtime() - start;
  }

  // Whether particles moved far enough from the last build to need a new Morton order (the
  // caller drifts every leaf, then rebuilds).
  bool needs_rebuild() const { return needs_rebuild_; }
  // Whether a step with `active_count` active particles may build the Verlet lists
  // (choose_source), which reads every particle. (Lists built earlier serve a later step whatever
  // its drift: stale partners are skipped like stale leaves.)
  bool may_build_lists(std::size_t active_count) const { return 4 * active_count >= positions_.size(); }

  // Before the force loop (h and the bins stay fixed until it ends) the same pass also fills the
  // partners' dense state, so that screening a partner does not touch its particle. Only the
  // current leaves (lazy drift) are refitted: the others' particles are neither drifted nor read.
  void refit(const std::vector<Part>& parts, bool before_force_loop = false) {
    if (before_force_loop) partners_.resize(parts.size());
    auto refit_particle = [&](std::size_t i) {
      const Part& p = parts[i];
      positions_[i] = tree_position(parts, i);
      supports_[i] = K::gamma * p.h;
      if (before_force_loop) partners_[i] = {arena::end_of_step(p), 1.0 / p.h, p.time_bin};
    };
    if (all_current_) {  // (in parallel: a step that drifts all refits every particle twice)
      const auto n = static_cast<std::int64_t>(parts.size());
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) refit_particle(static_cast<std::size_t>(i));
      tree_.refit_leaves(tree_.leaves(), positions_, supports_);  // the same boxes as tree_.refit
      return;
    }
    const auto n = static_cast<std::int64_t>(current_leaves_.size());
#pragma omp parallel for schedule(static) if (n > 256)
    for (std::int64_t k = 0; k < n; ++k) {
      const TreeNode& leaf = tree_.nodes()[current_leaves_[k]];
      for (auto i = leaf.begin; i < leaf.end; ++i) refit_particle(i);
    }
    tree_.refit_leaves(current_leaves_, positions_, supports_);
  }

  // ---- lazy drift (docs/physics.md 3.7) ----------------------------------------------------------
  // Each leaf's particles are drifted to its own tick. A step drifts the leaves its loops can
  // reach (touched_leaves) and the loops skip the others, which are provably out of every
  // active particle's reach. Snapshots, statistics rows, gravity, list builds and tree rebuilds
  // drift every leaf first.
  IntegerTime now() const { return now_; }
  IntegerTime leaf_tick(std::int32_t leaf) const { return leaf_tick_[leaf]; }
  bool all_current() const { return all_current_; }
  // The leaves at this step's tick (every leaf when all_current()).
  const std::vector<std::int32_t>& current_leaves() const { return current_leaves_; }
  // A new step at tick `now`: no leaf is current until drifted to it.
  void start_step(IntegerTime now) {
    now_ = now;
    current_leaves_.clear();
    all_current_ = false;
  }
  // `leaves` drifted to `ti` by the caller, then refitted: every leaf (to this step's tick or a
  // snapshot's, before the next step starts), or stale leaves to this step's tick.
  // `moved_far`: whether a particle of theirs moved far from the last build (see moved_far()).
  void leaves_drifted(const std::vector<std::int32_t>& leaves, IntegerTime ti, bool moved_far,
                      const std::vector<Part>& parts) {
    needs_rebuild_ = needs_rebuild_ || moved_far;
    if (leaves.size() == tree_.leaves().size()) {
      std::fill(leaf_tick_.begin(), leaf_tick_.end(), ti);
      all_current_ = true;
      refit(parts);
      if (ti == now_)
        current_leaves_ = tree_.leaves();
      else
        current_leaves_.clear(), all_current_ = false;
      return;
    }
    for (const auto leaf : leaves) leaf_tick_[leaf] = now_;
    current_leaves_.insert(current_leaves_.end(), leaves.begin(), leaves.end());
    all_current_ = current_leaves_.size() == tree_.leaves().size();
    refit(parts);
  }
  // Any particle moved at most `displacement` more, drifted yet or not: that much of the Verlet
  // lists' skin is used up.
  void moved_at_most(double displacement) { list_drift_ += displacement; }

  // The stale leaves (not at this step's tick) that hold a particle within the reach of an active
  // leaf's particles: within search_margin x their H (the density loop's first gather), or within
  // the particle's own H (the symmetric force partners). Positions and H are bounded from each
  // leaf's last fit: a leaf's particles moved at most leaf_speed x the time since (v_full changes
  // only in kicks, which refresh leaf_speed), and H grew at most by h_growth (the time step bounds
  // dh/dt, docs/physics.md 3.1).
  template <class Duration>
  std::vector<std::int32_t> touched_leaves(const std::vector<std::int32_t>& active_leaves,
                                           const std::vector<double>& leaf_speed, Duration&& duration,
                                           double h_growth) {
    const auto& nodes = tree_.nodes();
    slack_.assign(nodes.size(), 0.0);
    for (const auto leaf : tree_.leaves())
      if (leaf_tick_[leaf] != now_) slack_[leaf] = leaf_speed[leaf] * duration(now_ - leaf_tick_[leaf]);
    for (auto index = static_cast<std::int64_t>(nodes.size()) - 1; index >= 0; --index)
      for (std::int32_t c = 0; c < nodes[index].num_children; ++c)
        slack_[index] = std::max(slack_[index], slack_[nodes[index].first_child + c]);
    covered_.assign(nodes.size(), 0.0);
    for (const auto leaf : active_leaves) covered_[leaf] = search_margin * h_growth * nodes[leaf].H_max;
    return stale_within(active_leaves, h_growth);
  }
  // After an incomplete gather (DensityLoop::run): the stale leaves within twice the reach
  // covered so far around each of `leaves`.
  std::vector<std::int32_t> widen_reach(const std::vector<std::int32_t>& leaves, double h_growth) {
    for (const auto leaf : leaves) covered_[leaf] *= 2;
    return stale_within(leaves, h_growth);
  }
  // ---- drift ----------------------------------------------------------------------------------
  // Whether a particle now at x moved far enough from the last build to need a new Morton order.
  bool moved_far(std::size_t i, const Vec3& x) const {
    return norm2(box_.nearest(x - x_at_build_[i])) > rebuild_distance2_;
  }

  // ---- neighbour source: Verlet lists or tree walks -------------------------------------------
  // Picks this loop's source of candidates. The lists serve while every particle's margin x H
  // plus twice the largest displacement since their build fits in its list
  // (NeighbourLists::covers); the density loop gathers within what the list reaches, beyond H.
  // Otherwise they are rebuilt, for all particles, when at least a quarter are active; a step
  // with fewer active particles walks the tree for them instead (a rebuild would cost more).
  void choose_source(double margin, std::size_t active_count, RunSummary& summary) {
    bool valid = lists_valid_;
    if (valid) {
#pragma omp parallel for schedule(static) reduction(&& : valid)
      for (std::size_t i = 0; i < positions_.size(); ++i)  // a stale particle is nobody's partner
        valid = valid && (stale(static_cast<std::uint32_t>(i)) ||
                          lists_.covers(static_cast<std::uint32_t>(i), margin * supports_[i], list_drift_));
    }
    lists_in_use_ = valid;
    if (valid || 4 * active_count < positions_.size()) return;
    const auto start = omp_get_wtime();
    lists_.build(tree_, positions_, supports_, list_scale_);
    list_drift_ = 0;
    lists_valid_ = lists_in_use_ = true;
    ++summary.list_builds;
    summary.phases["lists"] += omp_get_wtime() - start;
  }

  // Walks the tree for the particles of `node` active at `now` (their supports times `margin`),
  // unless the lists are in use; returns the node. `reach`: the walk's radius (0 without a walk).
  const TreeNode& walk_leaf(const TreeNode& node, const std::vector<Part>& parts, IntegerTime now, WalkKind kind,
                            double margin, std::vector<LeafHit>& hits, double* reach = nullptr) const {
    hits.clear();
    if (reach) *reach = 0;
    if (lists_in_use_) return node;
    constexpr double inf = std::numeric_limits<double>::infinity();
    Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    double H_max = 0;
    for (auto i = node.begin; i < node.end; ++i) {
      if (arena::end_of_step(parts[i]) != now) continue;
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], positions_[i][a]), hi[a] = std::max(hi[a], positions_[i][a]);
      H_max = std::max(H_max, supports_[i]);
    }
    tree_.walk(lo, hi, margin * H_max, kind, hits);
    drop_stale(hits);
    if (reach) *reach = margin * H_max;
    return node;
  }

  // ---- the density gather ---------------------------------------------------------------------
  // How far the density loop gathers for particle i at first: margin x H, within the list's
  // reach (at least H, as the lists are in use), so that the lists serve while H changes less
  // than the reach allows.
  double first_gather_radius(std::uint32_t i) const {
    double gathered = search_margin * supports_[i];
    if (lists_in_use_) gathered = std::min(gathered, lists_.reach(i, list_drift_));
    return gathered;
  }

  // All j != i within `radius` of particle i, in tree-walk order. `leaf_hits` is the walk of
  // i's leaf (nullptr when the h solve asks beyond it): i's list serves if it covers the radius,
  // else the leaf's walk, else a walk for i alone into `own_hits`. Returns false when the radius
  // reaches beyond what this step drifted (the caller widens the reach and gathers again).
  bool gather(std::uint32_t i, double radius, const std::vector<LeafHit>* leaf_hits, std::vector<LeafHit>& own_hits,
              NeighbourList& list) const {
    list.clear();
    const bool from_list = lists_in_use_ && lists_.covers(i, radius, list_drift_);
    const auto* hits = leaf_hits ? leaf_hits : &own_hits;
    bool complete = true;
    if (!from_list && (lists_in_use_ || !leaf_hits)) {
      tree_.walk(positions_[i], positions_[i], radius, WalkKind::gather, own_hits);
      complete = !drop_stale(own_hits) || radius <= covered_[leaf_of_[i]];
      hits = &own_hits;
    }
    // Every candidate's separation and r^2 straight into the list's columns (candidate_columns:
    // in SIMD lanes), then the entries within the radius moved up without a branch (about one
    // candidate in five or six falls outside it, at random), then their distances' square roots
    // in SIMD lanes. (The h solve sets the kernel values of every entry.)
    list.room(candidate_bound(i, *hits, from_list));
    const std::size_t first = list.size();
    const Columns out{list.j() + first, list.dx() + first, list.dy() + first, list.dz() + first, list.r() + first};
    std::size_t m = 0;
    const bool skipped = candidate_columns(i, radius, WalkKind::gather, *hits, from_list, out, m);
    std::size_t n = 0;
    const double radius2 = radius * radius;
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t j = out.j[k];
      const double x = out.dx[k], y = out.dy[k], z = out.dz[k], r2 = out.r2[k];
      out.j[n] = j, out.dx[n] = x, out.dy[n] = y, out.dz[n] = z, out.r2[n] = r2;
      n += r2 < radius2 ? 1 : 0;
    }
    double* r = out.r2;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) r[k] = std::sqrt(r[k]);
    list.keep(n);
    return complete && (!skipped || radius <= covered_[leaf_of_[i]]);
  }

  // ---- force partners -------------------------------------------------------------------------
  static constexpr auto skip_none = [](std::uint32_t, const PartnerState&) { return false; };

  // Calls visit(j, dx, r2) for every force partner j of particle i (r_ij < max(H_i, H_j)) that
  // `skip(j, state)` does not leave to another particle, in tree-walk order; then sets i's
  // neighbour-bin extrema (over every partner, skipped or not) for the limiter. Returns the number
  // of partners. `hits` is the symmetric walk of i's leaf unless the lists are in use (they then
  // cover every partner: choose_source(1.0) ran after the last h change). The partner states
  // are those of the last refit before the force loop.
  template <class Skip, class Visit>
  std::uint64_t for_each_force_partner(std::uint32_t i, Part& pi, const std::vector<LeafHit>& hits, Skip&& skip,
                                       Visit&& visit) const {
    constexpr TimeBin no_bin = std::numeric_limits<TimeBin>::max();
    TimeBin min_bin = no_bin, max_bin = 0;
    const double Hi = supports_[i];
    const double Hi2 = Hi * Hi;
    // The candidates' separations and r^2 as columns (in SIMD lanes), then the partners among
    // them, without a branch per candidate (about half the candidates are partners, so a branch
    // would be mispredicted about every other time); then the visits. The symmetric loop leaves
    // about half of the partners to them, dropped without a branch too.
    thread_local CandidateStore store;
    const Columns c = store.room(candidate_bound(i, hits, lists_in_use_));
    std::size_t m = 0;
    candidate_columns(i, Hi, WalkKind::symmetric, hits, lists_in_use_, c, m);
    thread_local std::vector<std::uint32_t> partners;  // the partners' places in the columns
    if (partners.size() < m) partners.resize(std::max(m, 2 * partners.size()));
    std::size_t n = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const double r2 = c.r2[k];
      const double Hj = supports_[c.j[k]];
      partners[n] = static_cast<std::uint32_t>(k);
      n += static_cast<std::size_t>((r2 < Hi2) | (r2 < Hj * Hj));
    }
    auto visit_partner = [&](std::size_t k) { visit(c.j[k], Vec3{c.dx[k], c.dy[k], c.dz[k]}, c.r2[k]); };
    auto extend_bins = [&](TimeBin bin) {
      min_bin = std::min(min_bin, bin > 0 ? bin : no_bin);
      max_bin = std::max(max_bin, bin);
    };
    if constexpr (std::is_same_v<std::decay_t<Skip>, std::decay_t<decltype(skip_none)>>) {
      for (std::size_t p = 0; p < n; ++p) {
        visit_partner(partners[p]);
        extend_bins(partners_[c.j[partners[p]]].bin);
      }
    } else {
      thread_local std::vector<std::uint32_t> kept;
      kept.resize(n);
      std::size_t count = 0;
      for (std::size_t p = 0; p < n; ++p) {
        const std::uint32_t j = c.j[partners[p]];
        const PartnerState& state = partners_[j];
        extend_bins(state.bin);
        kept[count] = partners[p];
        count += static_cast<std::size_t>(!skip(j, state));
      }
      for (std::size_t k = 0; k < count; ++k) visit_partner(kept[k]);
    }
    pi.min_ngb_bin = min_bin == no_bin ? 0 : min_bin;
    pi.max_ngb_bin = max_bin;
    return n;
  }

  // ---- the limiter's search -------------------------------------------------------------------
  // For every particle i of `group` (in tree order) and every j within H_i of it whose bins[j]
  // (a byte per particle, by index) is above above(i), j != i excluded only by distance, calls
  // mark(i, j); the j for which it returns true are collected (in no fixed order). Runs of the
  // group in one leaf share a tree walk; a hit leaf whose largest bin is not above above(i) is
  // skipped whole, the bins before the positions. The runs are searched in parallel, so `mark`
  // must be safe to call concurrently.
  template <class Above, class Mark>
  std::vector<std::uint32_t> collect_within_support(const std::vector<std::uint32_t>& group,
                                                    const std::vector<TimeBin>& bins, Above&& above,
                                                    Mark&& mark) const {
    std::vector<std::uint32_t> collected;
    std::vector<std::size_t> run_begin;
    for (std::size_t k = 0; k < group.size(); ++k)
      if (k == 0 || leaf_of_[group[k]] != leaf_of_[group[k - 1]]) run_begin.push_back(k);
    run_begin.push_back(group.size());
#pragma omp parallel
    {
      std::vector<LeafHit> hits;
      std::vector<TimeBin> hit_max;  // per hit: its particles' largest bin
      std::vector<std::uint32_t> marked;
#pragma omp for schedule(dynamic, 1) nowait
      for (std::size_t g = 0; g < run_begin.size() - 1; ++g) {
        constexpr double inf = std::numeric_limits<double>::infinity();
        Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
        double H_max = 0;
        TimeBin lowest = std::numeric_limits<TimeBin>::max();  // the smallest above(i) of the run
        for (std::size_t k = run_begin[g]; k < run_begin[g + 1]; ++k) {
          const Vec3& x = positions_[group[k]];
          for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
          H_max = std::max(H_max, supports_[group[k]]);
          lowest = std::min<TimeBin>(lowest, above(group[k]));
        }
        tree_.walk(lo, hi, H_max, WalkKind::gather, hits);
        drop_stale(hits);
        hit_max.resize(hits.size());
        std::size_t kept = 0;  // the hits with a particle above the run's lowest floor
        for (std::size_t h = 0; h < hits.size(); ++h) {
          const TimeBin top = *std::max_element(bins.begin() + hits[h].begin, bins.begin() + hits[h].end);
          if (top <= lowest) continue;
          hits[kept] = hits[h];
          hit_max[kept++] = top;
        }
        hits.resize(kept);
        for (std::size_t k = run_begin[g]; k < run_begin[g + 1]; ++k) {
          const std::uint32_t i = group[k];
          const Vec3& xi = positions_[i];
          const double H = supports_[i];
          const TimeBin floor = above(i);
          for (std::size_t h = 0; h < hits.size(); ++h) {
            const LeafHit& hit = hits[h];
            if (hit_max[h] <= floor || hit.distance2(xi) >= H * H) continue;
            for (auto j = hit.begin; j < hit.end; ++j)
              if (bins[j] > floor && norm2(separation(xi, positions_[j], hit)) < H * H && mark(i, j))
                marked.push_back(j);
          }
        }
      }
#pragma omp critical
      collected.insert(collected.end(), marked.begin(), marked.end());
    }
    return collected;
  }

  // ---- restart --------------------------------------------------------------------------------
  // The tree is rebuilt from the positions of its last build and refitted, which reproduces the
  // interrupted run's tree exactly (the lists are rebuilt when next needed, which changes no sum).
  void save(RestartWriter& out) const {
    out.put_vector(x_at_build_);
    out.put_vector(leaf_tick_);
    out.put(rebuild_distance2_), out.put(needs_rebuild_), out.put(now_);
  }
  void restore(RestartReader& in, const std::vector<Part>& parts) {
    x_at_build_ = in.get_vector<Vec3>();
    const auto ticks = in.get_vector<IntegerTime>();
    rebuild_distance2_ = in.get<double>(), needs_rebuild_ = in.get<bool>(), now_ = in.get<IntegerTime>();
    if (x_at_build_.size() != parts.size()) throw InputError(in.origin() + ": particle count differs from the tree's");
    positions_ = x_at_build_;
    supports_.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) supports_[i] = K::gamma * parts[i].h;
    tree_.build(positions_, supports_, box_);
    ++builds_;
    all_current_ = true;
    refit(parts);
    index_leaves();
    if (ticks.size() != tree_.nodes().size()) throw InputError(in.origin() + ": node count differs from the tree's");
    leaf_tick_ = ticks;
    current_leaves_.clear();
    for (const auto leaf : tree_.leaves())
      if (leaf_tick_[leaf] == now_) current_leaves_.push_back(leaf);
    all_current_ = current_leaves_.size() == tree_.leaves().size();
  }

 private:
  // A particle's candidates as columns: index, x_i - x_j, r^2.
  struct Columns {
    std::uint32_t* j;
    double *dx, *dy, *dz, *r2;
  };
  // Per thread storage for the force partners' candidate columns (kept at its largest size).
  struct CandidateStore {
    std::vector<std::uint32_t> j;
    std::vector<double> dx, dy, dz, r2;
    Columns room(std::size_t m) {
      if (j.size() < m) {
        const std::size_t size = std::max(m, 2 * j.size());
        j.resize(size), dx.resize(size), dy.resize(size), dz.resize(size), r2.resize(size);
      }
      return {j.data(), dx.data(), dy.data(), dz.data(), r2.data()};
    }
  };

  // Drops the stale leaves from a walk's hits; returns whether it dropped any.
  bool drop_stale(std::vector<LeafHit>& hits) const {
    if (all_current_) return false;
    const auto before = hits.size();
    std::erase_if(hits, [&](const LeafHit& hit) { return leaf_tick_[leaf_of_[hit.begin]] != now_; });
    return hits.size() != before;
  }

  // The stale leaves with a particle within covered_[leaf] of a particle of one of `leaves`, or
  // within its own grown H of one (symmetric), in tree order; positions widened by slack_.
  std::vector<std::int32_t> stale_within(const std::vector<std::int32_t>& leaves, double h_growth) const {
    const auto& nodes = tree_.nodes();
    std::vector<std::uint8_t> mark(nodes.size(), 0);
    const auto n = static_cast<std::int64_t>(leaves.size());
#pragma omp parallel if (n > 64)
    {
      std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 16)
      for (std::int64_t k = 0; k < n; ++k) {
        const TreeNode& node = nodes[leaves[k]];
        const double s = slack_[leaves[k]];
        tree_.walk(node.lo - Vec3{s, s, s}, node.hi + Vec3{s, s, s}, covered_[leaves[k]], WalkKind::symmetric, hits,
                   h_growth, slack_);
        for (const auto& hit : hits) {
          const auto leaf = leaf_of_[hit.begin];
          if (leaf_tick_[leaf] != now_) std::atomic_ref<std::uint8_t>(mark[leaf]).store(1, std::memory_order_relaxed);
        }
      }
    }
    std::vector<std::int32_t> stale;
    for (const auto leaf : tree_.leaves())
      if (mark[leaf]) stale.push_back(leaf);
    return stale;
  }

  // Per particle its leaf: after every tree build.
  void index_leaves() {
    leaf_of_.resize(positions_.size());
    for (const auto leaf : tree_.leaves())
      for (auto i = tree_.nodes()[leaf].begin; i < tree_.nodes()[leaf].end; ++i) leaf_of_[i] = leaf;
  }

  // The tree's coordinates stay continuous between builds: a particle that wrapped around the
  // periodic box since the build keeps its unwrapped position here (p.x is wrapped), so that its
  // leaf's box stays small and the Morton order need not be rebuilt when particles wrap. Pair
  // separations are taken from these coordinates, nearest image.
  Vec3 tree_position(const std::vector<Part>& parts, std::size_t i) const {
    Vec3 x = parts[i].x;
    if (!box_.periodic) return x;
    for (int a = 0; a < 3; ++a) {
      const double L = box_.size[a], d = x[a] - x_at_build_[i][a];
      if (d > 0.5 * L)
        x[a] -= L;
      else if (d < -0.5 * L)
        x[a] += L;
    }
    return x;
  }

  // Separation x_i - x_j for a particle of a hit leaf (nearest image). Exactly antisymmetric in
  // i and j (IEEE subtraction is), so both sides of a pair agree on whether it is in range.
  Vec3 separation(const Vec3& xi, const Vec3& xj, const LeafHit& hit) const {
    if (hit.needs_nearest_image) return box_.nearest(xi - xj);
    return (xi - xj) - hit.shift;
  }

  // At most how many candidates candidate_columns writes for particle i.
  std::size_t candidate_bound(std::uint32_t i, const std::vector<LeafHit>& hits, bool from_list) const {
    if (from_list) return lists_.of(i).size();
    std::size_t bound = 0;
    for (const auto& hit : hits) bound += hit.end - hit.begin;
    return bound;
  }

  // Writes every candidate partner j != i into `out` (count of them in `count`), with x_i - x_j
  // (nearest image) and r^2: i's list (from_list), else the particles of the hit leaves within
  // `reach` of i (symmetric: within max(reach, leaf H)). Both orders are the tree-walk order, so
  // the sums do not depend on the source. The indices first, then the separations of a list or
  // a leaf in one loop in SIMD lanes (the same arithmetic as one at a time, so the same bits).
  // Returns whether it skipped stale list partners (the hits hold current leaves only).
  bool candidate_columns(std::uint32_t i, double reach, WalkKind kind, const std::vector<LeafHit>& hits, bool from_list,
                         const Columns& out, std::size_t& count) const {
    const Vec3 xi = positions_[i];
    const Vec3* x = positions_.data();
    const Box box = box_;
    std::uint32_t* oj = out.j;
    std::size_t n = 0;
    bool skipped = false;
    if (from_list) {
      const auto list = lists_.of(i);
      list.decode_into(oj);
      n = list.size();
      if (!all_current_) {
        std::size_t current = 0;
        for (std::size_t k = 0; k < n; ++k) {  // a stale particle is nobody's partner
          const std::uint32_t j = oj[k];
          const bool is_stale = stale(j);
          oj[current] = j;
          skipped = skipped || is_stale;
          current += is_stale ? 0 : 1;
        }
        n = current;
      }
      separations<true>(x, positions_.size(), xi, box, Vec3{}, oj, 0, n, out);
      count = n;
      return skipped;
    }
    for (const auto& hit : hits) {
      const double R = kind == WalkKind::symmetric ? std::max(reach, hit.H_max) : reach;
      if (hit.distance2(xi) >= R * R) continue;
      const std::size_t start = n;
      for (auto j = hit.begin; j < hit.end; ++j) {
        oj[n] = j;
        n += j != i ? 1 : 0;
      }
      if (hit.needs_nearest_image)
        separations<true>(x, positions_.size(), xi, box, Vec3{}, oj, start, n, out);
      else
        separations<false>(x, positions_.size(), xi, box, hit.shift, oj, start, n, out);
    }
    count = n;
    return false;
  }

  bool stale(std::uint32_t i) const { return !all_current_ && leaf_tick_[leaf_of_[i]] != now_; }

  // The separations x_i - x_j (their nearest image, or less `shift`) and r^2 of the candidates
  // oj[first .. last) into the columns. Four candidates at a time, each x_j read as one 32-byte
  // load (its x, y, z and the next particle's x, unused) and transposed into x, y and z lanes:
  // a third of the loads of the gathers GCC vectorises `x[oj[k]]` into (an element load and an
  // insert per coordinate), which bound the screening of the list candidates (perf, Sod 73 728
  // particles: bench/issue19_results.md, session 14). The same operations in the same order as
  // box.nearest and norm2 (the particle whose load would end past the array, and the tail, take
  // them one at a time), so the same bits.
  template <bool nearest_image>
  static void separations(const Vec3* x, std::size_t size, Vec3 xi, const Box& box, Vec3 shift, const std::uint32_t* oj,
                          std::size_t first, std::size_t last, const Columns& out) {
    using v4d = double __attribute__((vector_size(32)));
    constexpr double no_period = std::numeric_limits<double>::infinity();
    double L[3], half[3];
    for (int a = 0; a < 3; ++a) L[a] = box.size[a], half[a] = box.periodic ? 0.5 * L[a] : no_period;
    const auto one = [&](std::size_t k) {
      const Vec3 d = nearest_image ? box.nearest(xi - x[oj[k]]) : (xi - x[oj[k]]) - shift;
      out.dx[k] = d.x, out.dy[k] = d.y, out.dz[k] = d.z, out.r2[k] = norm2(d);
    };
    // (By reference: a 32-byte vector passed by value changes the ABI without AVX, -Wpsabi.)
    const auto wrap = [](v4d& d, double period, double half_period) {
      d = d > half_period ? d - period : (d < -half_period ? d + period : d);
    };
    const std::uint32_t end = static_cast<std::uint32_t>(size - 1);  // x[end]'s load would overrun
    std::size_t k = first;
    for (; k + 4 <= last; k += 4) {
      const std::uint32_t j0 = oj[k], j1 = oj[k + 1], j2 = oj[k + 2], j3 = oj[k + 3];
      if ((j0 >= end) | (j1 >= end) | (j2 >= end) | (j3 >= end)) {
        for (std::size_t q = k; q < k + 4; ++q) one(q);
        continue;
      }
      v4d a0, a1, a2, a3;
      std::memcpy(&a0, x + j0, sizeof a0), std::memcpy(&a1, x + j1, sizeof a1);
      std::memcpy(&a2, x + j2, sizeof a2), std::memcpy(&a3, x + j3, sizeof a3);
      const v4d xz01 = __builtin_shufflevector(a0, a1, 0, 4, 2, 6), xz23 = __builtin_shufflevector(a2, a3, 0, 4, 2, 6);
      const v4d y01 = __builtin_shufflevector(a0, a1, 1, 5, 1, 5), y23 = __builtin_shufflevector(a2, a3, 1, 5, 1, 5);
      const v4d X = __builtin_shufflevector(xz01, xz23, 0, 1, 4, 5),
                Z = __builtin_shufflevector(xz01, xz23, 2, 3, 6, 7);
      const v4d Y = __builtin_shufflevector(y01, y23, 0, 1, 4, 5);
      v4d dx = xi.x - X, dy = xi.y - Y, dz = xi.z - Z;
      if constexpr (nearest_image) {
        wrap(dx, L[0], half[0]), wrap(dy, L[1], half[1]), wrap(dz, L[2], half[2]);
      } else {
        dx = dx - shift.x, dy = dy - shift.y, dz = dz - shift.z;
      }
      const v4d r2 = dx * dx + dy * dy + dz * dz;
      std::memcpy(out.dx + k, &dx, sizeof dx), std::memcpy(out.dy + k, &dy, sizeof dy);
      std::memcpy(out.dz + k, &dz, sizeof dz), std::memcpy(out.r2 + k, &r2, sizeof r2);
    }
    for (; k < last; ++k) one(k);
  }

  Box box_;
  double list_scale_;
  NeighbourTree tree_;
  std::vector<Vec3> positions_;         // tree coordinates (see tree_position)
  std::vector<Vec3> x_at_build_;        // positions at the last build
  std::vector<double> supports_;        // H = gamma h, at the last refit
  std::vector<PartnerState> partners_;  // per particle, from refit(.., true): valid in the force loop
  std::vector<std::int32_t> leaf_of_;
  double rebuild_distance2_ = 0;
  bool needs_rebuild_ = true;
  NeighbourLists lists_;
  std::vector<IntegerTime> leaf_tick_;        // per node: the tick its (leaf's) particles are drifted to
  std::vector<std::int32_t> current_leaves_;  // the leaves at now_
  std::vector<double> slack_;                 // per node: bound on its particles' moves since its fit
  std::vector<double> covered_;               // per active leaf: the reach touched_leaves drifted
  IntegerTime now_ = 0;
  std::uint64_t builds_ = 0;
  bool all_current_ = true;
  double list_drift_ = 0;      // bound on any particle's displacement since the lists' build
  bool lists_valid_ = false;   // built for the current tree order
  bool lists_in_use_ = false;  // this loop's candidates come from the lists
};

}  // namespace arena
