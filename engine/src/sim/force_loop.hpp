#pragma once
// ForceLoop<S, K>: the hydrodynamic force loop of the active particles (docs/physics.md 2), after
// S::prepare_force. Schemes whose pair force is antisymmetric and costly (GIZMO's Riemann flux;
// they declare a PairShare) evaluate each pair of two active particles once: by its lower-index
// particle, which adds its own side and leaves the partner's share in its work block's share
// array; every active particle then takes the shares of all blocks, in block order. The active
// leaves are cut into a fixed number of contiguous blocks (at least 8, more only with more
// threads), so the sums do not depend on the thread count up to 8 threads or on the schedule.
// Both sides agree on which pairs are in range because separations are exactly antisymmetric.
// The other schemes gather: every active particle sums over all its partners. A gathering scheme
// that also gives an inactive partner a share (it declares an InactiveShare: ANARCHY-PU's
// conservative diffusion exchange) has its leaves cut into the same fixed blocks, each block
// leaving those shares in its own array, which every inactive particle then takes in block order:
// a sum in a fixed order, where adding into the partner directly would be in thread order.
// A symmetric scheme may leave inactive partners a share in the same arrays (it declares
// shares_to_inactive(params) and receive_inactive: GIZMO's conservative flux exchange), taken
// by every inactive particle in block order in the same way.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "core/zeroed_array.hpp"
#include "diagnostics/run_summary.hpp"
#include "hydro/force_pair_batch.hpp"
#include "hydro/pair_geometry.hpp"
#include "hydro/scheme_concept.hpp"
#include "neighbours/neighbour_search.hpp"
#include "time/stepper.hpp"

namespace arena {

// Per work block and particle, what a force loop's pairs left for partners (schemes with a
// PairShare or an InactiveShare only).
template <class S>
struct SharesOf {
  using type = std::monostate;
};
template <class S>
requires requires { typename S::PairShare; }
struct SharesOf<S> {
  using type = std::vector<ZeroedArray<typename S::PairShare>>;  // written only where pairs reach
};
template <class S>
requires requires { typename S::InactiveShare; }
struct SharesOf<S> {
  using type = std::vector<ZeroedArray<typename S::InactiveShare>>;
};

template <Scheme S, kernels::Kernel K>
class ForceLoop {
 public:
  using Part = typename S::Part;
  using Search = NeighbourSearch<Part, K>;
  static constexpr bool symmetric = requires { typename S::PairShare; };
  static constexpr bool inactive_shares = requires { typename S::InactiveShare; };
  static constexpr bool symmetric_inactive =
      symmetric && requires(Part & p, typename S::PairShare& share, const typename S::Params& params) {
    { S::shares_to_inactive(params) } -> std::convertible_to<bool>;
    S::receive_inactive(p, share);
  };
  // A scheme whose force_pair reads a partner through its ForceSource (packed per particle as the
  // loop starts) without evaluating pairs once (DU, DA).
  static constexpr bool with_sources = !symmetric && !inactive_shares && requires { typename S::ForceSource; };

  // The caller has refitted the tree with the partner states and chosen the neighbour source
  // for margin 1.
  void run(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
           const typename S::Params& params, RunSummary& summary) {
    const auto start = omp_get_wtime();
    const double dt_factor = stepper.timeline().time_base();
    const auto& leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
#pragma omp parallel for schedule(static)
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      const TreeNode& node = nodes[leaves[l]];
      for (auto i = node.begin; i < node.end; ++i)
        if (stepper.is_active(parts[i])) S::prepare_force(parts[i], params, dt_factor * bin_step(parts[i].time_bin));
    }
    std::uint64_t pairs = 0;
    if constexpr (symmetric) {
      pairs = run_symmetric(parts, search, stepper, params);
    } else if constexpr (inactive_shares) {
      pairs = run_gather_in_blocks(parts, search, stepper, params);
    } else {
      if constexpr (with_sources) fill_sources(parts, search);
#pragma omp parallel reduction(+ : pairs)
      {
        std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 1)
        for (std::size_t l = 0; l < leaves.size(); ++l) {
          const TreeNode& node =
              search.walk_leaf(nodes[leaves[l]], parts, stepper.now(), WalkKind::symmetric, 1.0, hits);
          for (auto i = node.begin; i < node.end; ++i)
            if (stepper.is_active(parts[i]))
              pairs += force_particle(parts, search, params, i, hits, nullptr, force_sources_.data());
        }
      }
    }
    summary.force_pairs += pairs;
    summary.phases["force"] += omp_get_wtime() - start;
  }

 private:
  void fill_all_sources(const std::vector<Part>& parts) {
    force_sources_.resize(parts.size());
    const auto n = static_cast<std::int64_t>(parts.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t j = 0; j < n; ++j) force_sources_[j] = S::force_source(parts[j]);
  }

  // The sources of every particle a force partner can be: those of the leaves drifted this step.
  void fill_sources(const std::vector<Part>& parts, const Search& search) {
    if (search.all_current()) return fill_all_sources(parts);
    force_sources_.resize(parts.size());
    const auto& leaves = search.current_leaves();
    const auto& nodes = search.tree().nodes();
    const auto n = static_cast<std::int64_t>(leaves.size());
#pragma omp parallel for schedule(static) if (n > 256)
    for (std::int64_t k = 0; k < n; ++k)
      for (auto j = nodes[leaves[k]].begin; j < nodes[leaves[k]].end; ++j)
        force_sources_[j] = S::force_source(parts[j]);
  }

  // The partners go through a ForcePairBatch (hydro/force_pair_batch.hpp): their kernel geometry
  // (square root, 1/r, both kernel evaluations) in one vectorised loop per chunk, then the
  // scheme's pair force one partner at a time, in tree-walk order as before (the same sums).
  // 1/h_j is the partner state's (1.0 / h_j at the refit before this loop: the same bits).
  // sources: the partners' ForceSource (with_sources). share_for(j): where the pair leaves an
  // inactive partner j its share (InactiveShare schemes).
  template <class ShareFor>
  static std::uint64_t force_particle(std::vector<Part>& parts, const Search& search, const typename S::Params& params,
                                      std::uint32_t i, const std::vector<LeafHit>& hits, ShareFor share_for,
                                      const ForceSourceOf<S>* sources) {
    (void)sources;  // read with_sources only
    Part& pi = parts[i];
    S::force_reset(pi);
    const double hi_inv = 1.0 / pi.h;
    const double Hi2 = search.support(i) * search.support(i);
    ForcePairBatch batch;
    auto flush = [&] {
      batch.geometry<K>(hi_inv, Hi2);
      if constexpr (with_sources && requires { S::force_chunk(pi, sources, batch, params); }) {
        S::force_chunk(pi, sources, batch, params);  // the chunk's pairs in SIMD lanes, the same sums
        batch.n = 0;
        return;
      }
      for (int k = 0; k < batch.n; ++k) {
        const std::uint32_t j = batch.j[k];
        if constexpr (inactive_shares)
          S::force_pair(pi, parts[j], batch.pair(k), params, share_for(j));
        else if constexpr (with_sources)
          S::force_pair(pi, sources[j], batch.pair(k), params);
        else
          S::force_pair(pi, parts[j], batch.pair(k), params);
      }
      batch.n = 0;
    };
    const auto pairs =
        search.for_each_force_partner(i, pi, hits, Search::skip_none, [&](std::uint32_t j, const Vec3& dx, double r2) {
          batch.add(j, false, dx, r2, search.partner(j).h_inv);
          if (batch.full()) flush();
        });
    if (batch.n > 0) flush();
    S::end_force(pi);
    return pairs;
  }

  // The shares' arrays, one per work block, sized for the particles; their touched pages go when
  // the tree is built again. Returns the number of blocks.
  std::size_t prepare_shares(std::size_t particles, const Search& search) {
    const std::size_t blocks = std::max<std::size_t>(8, static_cast<std::size_t>(omp_get_max_threads()));
    if (shares_.size() != blocks || shares_[0].size() != particles) {
      shares_.clear();
      for (std::size_t b = 0; b < blocks; ++b) shares_.emplace_back(particles);
    }
    // Another tree order, other pages: the pages touched so far go (all zero now: the receiving
    // loops reset what they read). Not when only the active leaves change, which is every step of
    // a run with few active particles: refaulting the pages each step took a third of a Sedov
    // 32^3 MFM run's wall (bench/issue19_results.md, session 15); its peak memory was unchanged.
    // ANARCHY-PU's one double per particle and block (64 B per particle at most, none where no
    // partner is inactive, as in Sod) stays resident: refaulting it after every tree build took
    // about half the page faults of a Sedov 32^3 run (bench/issue19_results.md, session 16).
    if (search.builds() != share_builds_) {
      if constexpr (symmetric)
        for (auto& block : shares_) block.release_pages();
      share_builds_ = search.builds();
    }
    return blocks;
  }

  // Every active particle of block b's active leaves (the same fixed share of them at any thread
  // count, so that the blocks' shares sum in one order), after its leaf's symmetric walk into hits.
  template <class Fn>
  void for_block_particles(std::size_t b, std::size_t blocks, std::vector<Part>& parts, const Search& search,
                           const Stepper<S, K>& stepper, std::vector<LeafHit>& hits, Fn&& fn) {
    const auto& active_leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
    const std::size_t leaves = active_leaves.size();
    for (std::size_t l = b * leaves / blocks; l < (b + 1) * leaves / blocks; ++l) {
      const TreeNode& node =
          search.walk_leaf(nodes[active_leaves[l]], parts, stepper.now(), WalkKind::symmetric, 1.0, hits);
      for (auto i = node.begin; i < node.end; ++i)
        if (stepper.is_active(parts[i])) fn(i);
    }
  }

  // The gather loop of an InactiveShare scheme: fixed blocks of active leaves, each leaving the
  // inactive partners' shares in its own array; then every particle in a block's reach takes that
  // block's share, in block order (S::receive_inactive resets what it takes).
  std::uint64_t run_gather_in_blocks(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
                                     const typename S::Params& params) {
    const std::size_t blocks = prepare_shares(parts.size(), search);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> reach(blocks);
    std::uint64_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
    {
      std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t b = 0; b < blocks; ++b) {
        std::uint32_t lowest = std::numeric_limits<std::uint32_t>::max(), highest = 0;
        auto& shares = shares_[b];
        auto share_for = [&](std::uint32_t j) -> typename S::InactiveShare& {
          if (!stepper.is_active(parts[j])) lowest = std::min(lowest, j), highest = std::max(highest, j);
          return shares[j];
        };
        for_block_particles(b, blocks, parts, search, stepper, hits, [&](std::uint32_t i) {
          pairs += force_particle(parts, search, params, i, hits, share_for, nullptr);
        });
        reach[b] = {lowest, highest};
      }
      // (implicit barrier: every share is written)
      std::uint32_t first = std::numeric_limits<std::uint32_t>::max(), last = 0;
      for (const auto& [lowest, highest] : reach) first = std::min(first, lowest), last = std::max(last, highest);
      if (first <= last) {
#pragma omp for schedule(static)
        for (std::size_t i = first; i <= last; ++i)
          for (std::size_t b = 0; b < blocks; ++b)
            if (i >= reach[b].first && i <= reach[b].second) S::receive_inactive(parts[i], shares_[b][i]);
      }
    }
    return pairs;
  }

  std::uint64_t run_symmetric(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
                              const typename S::Params& params) {
    const std::size_t blocks = prepare_shares(parts.size(), search);
    // The particle-index range each block's shares reach, so that a particle skips the others
    // (idle_reach: the inactive partners' shares, when the scheme gives them one).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> reach(blocks), idle_reach(blocks);
    bool to_inactive = false;
    if constexpr (symmetric_inactive) to_inactive = S::shares_to_inactive(params);
    const auto& active_leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
    const std::size_t leaves = active_leaves.size();
    if constexpr (!std::is_same_v<ForceSourceOf<S>, NoSource>) fill_symmetric_sources(parts, search, stepper);
    std::uint64_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
    {
      std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t b = 0; b < blocks; ++b) {
        std::uint32_t lowest = std::numeric_limits<std::uint32_t>::max(), highest = 0;
        std::pair<std::uint32_t, std::uint32_t> idle{lowest, 0};
        for_block_particles(b, blocks, parts, search, stepper, hits, [&](std::uint32_t i) {
          pairs += symmetric_particle(parts, search, stepper.now(), params, i, hits, shares_[b], lowest, highest,
                                      to_inactive ? &idle : nullptr);
        });
        reach[b] = {lowest, highest}, idle_reach[b] = idle;
      }
      // (implicit barrier: every share is written)
      if constexpr (symmetric_inactive) {
        std::uint32_t first = std::numeric_limits<std::uint32_t>::max(), last = 0;
        for (const auto& [lowest, highest] : idle_reach)
          first = std::min(first, lowest), last = std::max(last, highest);
        if (to_inactive && first <= last) {
#pragma omp for schedule(static) nowait
          for (std::size_t i = first; i <= last; ++i)
            if (!stepper.is_active(parts[i]))
              for (std::size_t b = 0; b < blocks; ++b)
                if (i >= idle_reach[b].first && i <= idle_reach[b].second) S::receive_inactive(parts[i], shares_[b][i]);
        }
      }
#pragma omp for schedule(dynamic, 1)
      for (std::size_t l = 0; l < leaves; ++l) {
        const TreeNode& node = nodes[active_leaves[l]];
        for (auto i = node.begin; i < node.end; ++i) {
          Part& p = parts[i];
          if (!stepper.is_active(p)) continue;
          for (std::size_t b = 0; b < blocks; ++b)
            if (i >= reach[b].first && i <= reach[b].second) S::receive_pair(p, shares_[b][i]);
          S::end_force(p);
        }
      }
    }
    return pairs;
  }

  // The sources of every particle a symmetric pair can read (a scheme without a ForceSource,
  // GIZMO, reads its partners in place): all of them while the lists are in
  // use (a quarter or more of the particles active), else those of the leaves that the active
  // leaves' symmetric walks hit (the walks for_block_particles makes again), since partners lie
  // in those leaves. Filling the 320-byte sources of all N took 9 % of a Sedov 32^3 MFM run
  // with ~3 % of the particles active (bench/issue19_results.md, session 15).
  void fill_symmetric_sources(const std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper) {
    if (search.lists_in_use()) return fill_all_sources(parts);
    force_sources_.resize(parts.size());
    const auto& active_leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
    const auto& all_leaves = search.tree().leaves();
    reached_.assign(nodes.size(), 0);
    const auto active = static_cast<std::int64_t>(active_leaves.size());
    const auto leaves = static_cast<std::int64_t>(all_leaves.size());
#pragma omp parallel
    {
      std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 4)
      for (std::int64_t l = 0; l < active; ++l) {
        search.walk_leaf(nodes[active_leaves[l]], parts, stepper.now(), WalkKind::symmetric, 1.0, hits);
        for (const auto& hit : hits)
          std::atomic_ref<std::uint8_t>(reached_[search.leaf_of(hit.begin)]).store(1, std::memory_order_relaxed);
      }
      // (implicit barrier: every reached leaf is marked)
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < leaves; ++k)
        if (reached_[all_leaves[k]])
          for (auto j = nodes[all_leaves[k]].begin; j < nodes[all_leaves[k]].end; ++j)
            force_sources_[j] = S::force_source(parts[j]);
    }
  }

  template <class Share>
  std::uint64_t symmetric_particle(std::vector<Part>& parts, const Search& search, IntegerTime now,
                                   const typename S::Params& params, std::uint32_t i, const std::vector<LeafHit>& hits,
                                   ZeroedArray<Share>& shares, std::uint32_t& lowest, std::uint32_t& highest,
                                   std::pair<std::uint32_t, std::uint32_t>* idle) {
    Part& pi = parts[i];
    S::force_reset(pi);
    const double hi_inv = 1.0 / pi.h;
    const double Hi2 = search.support(i) * search.support(i);
    // The partners go to the scheme in chunks (hydro/force_pair_batch.hpp), for its SIMD lanes.
    ForcePairBatch batch;
    auto flush = [&] {
      batch.geometry<K>(hi_inv, Hi2);
      S::force_batch(pi, parts.data(), force_sources_.data(), batch, params, shares.data());
      batch.n = 0;
    };
    // j evaluates a pair of two active particles with j < i, and leaves i's share.
    auto evaluated_by_j = [&](std::uint32_t j, const PartnerState& pj) { return (pj.end == now) & (j <= i); };
    const auto pairs =
        search.for_each_force_partner(i, pi, hits, evaluated_by_j, [&](std::uint32_t j, const Vec3& dx, double r2) {
          const auto& pj = search.partner(j);
          const bool j_active = pj.end == now;
          lowest = std::min(lowest, j_active ? j : lowest), highest = std::max(highest, j_active ? j : highest);
          if (idle && !j_active) idle->first = std::min(idle->first, j), idle->second = std::max(idle->second, j);
          batch.add(j, j_active, dx, r2, pj.h_inv);
          if (batch.full()) flush();
        });
    if (batch.n > 0) flush();
    return pairs;
  }

  std::vector<ForceSourceOf<S>> force_sources_;  // per particle: filled as the loop starts (with_sources, symmetric)
  typename SharesOf<S>::type shares_;            // per work block, the shares its pairs left for partners
  std::uint64_t share_builds_ = 0;               // the tree build the shares' pages were touched for
  std::vector<std::uint8_t> reached_;            // per node: a leaf some active leaf's walk hits (symmetric)
};

}  // namespace arena
