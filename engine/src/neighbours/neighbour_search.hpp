#pragma once
// NeighbourSearch<Part, K>: who is near whom, for every loop of a step. It owns the tree over the
// particles (Morton-sorted at each build, refitted in between), the Verlet lists and the choice
// between them and tree walks, the gather of the density loop, the screening of force partners
// (from a dense per-particle state) and the limiter's search around particles. A particle type
// needs x, h, ti_begin, time_bin, min_ngb_bin and max_ngb_bin (core/particle.hpp).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

  // ---- the tree -------------------------------------------------------------------------------
  // Sorts the particles into Morton order and builds the tree over them.
  void rebuild(std::vector<Part>& parts, RunSummary& summary) {
    const auto start = omp_get_wtime();
    std::vector<Vec3> x(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) x[i] = parts[i].x;
    const auto order = NeighbourTree::morton_order(x, box_);
    std::vector<Part> sorted(parts.size());
    for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = parts[order[k]];
    parts.swap(sorted);
    x_at_build_.resize(parts.size());
    positions_.resize(parts.size());
    supports_.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      x_at_build_[i] = positions_[i] = parts[i].x;
      supports_[i] = K::gamma * parts[i].h;
    }
    std::vector<double> h(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) h[i] = parts[i].h;
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    rebuild_distance2_ = std::pow(0.25 * h[h.size() / 2], 2);
    tree_.build(positions_, supports_, box_);
    index_leaves();
    needs_rebuild_ = false;
    lists_valid_ = false;  // particle indices changed
    ++summary.tree_rebuilds;
    summary.phases["tree"] += omp_get_wtime() - start;
  }

  // Refit every step; rebuild the Morton order only when particles moved far from the build.
  // Returns whether it rebuilt (the particles' order changed).
  bool update(std::vector<Part>& parts, RunSummary& summary) {
    if (needs_rebuild_) {
      rebuild(parts, summary);
      return true;
    }
    const auto start = omp_get_wtime();
    refit(parts);
    summary.phases["tree"] += omp_get_wtime() - start;
    return false;
  }

  // Before the force loop (h and the bins stay fixed until it ends) the same pass also fills the
  // partners' dense state, so that screening a partner does not touch its particle.
  void refit(const std::vector<Part>& parts, bool before_force_loop = false) {
    if (before_force_loop) partners_.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Part& p = parts[i];
      positions_[i] = tree_position(parts, i);
      supports_[i] = K::gamma * p.h;
      if (before_force_loop) partners_[i] = {arena::end_of_step(p), 1.0 / p.h, p.time_bin};
    }
    tree_.refit(positions_, supports_);
  }

  // ---- drift ----------------------------------------------------------------------------------
  // Whether a particle now at x moved far enough from the last build to need a new Morton order.
  bool moved_far(std::size_t i, const Vec3& x) const {
    return norm2(box_.nearest(x - x_at_build_[i])) > rebuild_distance2_;
  }
  // After a drift: the largest displacement of any particle in it, and whether any moved far.
  void drifted(double max_displacement, bool moved) {
    list_drift_ += max_displacement;
    needs_rebuild_ = needs_rebuild_ || moved;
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
      for (std::size_t i = 0; i < positions_.size(); ++i)
        valid = valid && lists_.covers(static_cast<std::uint32_t>(i), margin * supports_[i], list_drift_);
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
  // unless the lists are in use; returns the node.
  const TreeNode& walk_leaf(const TreeNode& node, const std::vector<Part>& parts, IntegerTime now, WalkKind kind,
                            double margin, std::vector<LeafHit>& hits) const {
    hits.clear();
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
    pi.min_ngb_bin = min_bin == no_bin ? 0 : min_bin;
    pi.max_ngb_bin = max_bin;
    return n;
  }

  // ---- the limiter's search -------------------------------------------------------------------
  // For every particle i of `group` (in tree order) and every j within H_i of it, j != i excluded
  // only by distance, calls mark(i, j); the j for which it returns true are collected (in no fixed
  // order). Runs of the group in one leaf share a tree walk; the runs are searched in parallel,
  // so `mark` must be safe to call concurrently.
  template <class Mark>
  std::vector<std::uint32_t> collect_within_support(const std::vector<std::uint32_t>& group, Mark&& mark) const {
    std::vector<std::uint32_t> collected;
    std::vector<std::size_t> run_begin;
    for (std::size_t k = 0; k < group.size(); ++k)
      if (k == 0 || leaf_of_[group[k]] != leaf_of_[group[k - 1]]) run_begin.push_back(k);
    run_begin.push_back(group.size());
#pragma omp parallel
    {
      std::vector<LeafHit> hits;
      std::vector<std::uint32_t> marked;
#pragma omp for schedule(dynamic, 1) nowait
      for (std::size_t g = 0; g < run_begin.size() - 1; ++g) {
        constexpr double inf = std::numeric_limits<double>::infinity();
        Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
        double H_max = 0;
        for (std::size_t k = run_begin[g]; k < run_begin[g + 1]; ++k) {
          const Vec3& x = positions_[group[k]];
          for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
          H_max = std::max(H_max, supports_[group[k]]);
        }
        tree_.walk(lo, hi, H_max, WalkKind::gather, hits);
        for (std::size_t k = run_begin[g]; k < run_begin[g + 1]; ++k) {
          const std::uint32_t i = group[k];
          const Vec3& xi = positions_[i];
          const double H = supports_[i];
          for (const auto& hit : hits) {
            if (hit.distance2(xi) >= H * H) continue;
            for (auto j = hit.begin; j < hit.end; ++j)
              if (norm2(separation(xi, positions_[j], hit)) < H * H && mark(i, j)) marked.push_back(j);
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
    out.put(rebuild_distance2_), out.put(needs_rebuild_);
  }
  void restore(RestartReader& in, const std::vector<Part>& parts) {
    x_at_build_ = in.get_vector<Vec3>();
    rebuild_distance2_ = in.get<double>(), needs_rebuild_ = in.get<bool>();
    if (x_at_build_.size() != parts.size()) throw InputError(in.origin() + ": particle count differs from the tree's");
    positions_ = x_at_build_;
    supports_.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) supports_[i] = K::gamma * parts[i].h;
    tree_.build(positions_, supports_, box_);
    refit(parts);
    index_leaves();
  }

 private:
  struct Partner {
    std::uint32_t j;
    Vec3 dx;
    double r2;
  };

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
  double list_drift_ = 0;      // bound on any particle's displacement since the lists' build
  bool lists_valid_ = false;   // built for the current tree order
  bool lists_in_use_ = false;  // this loop's candidates come from the lists
};

}  // namespace arena
