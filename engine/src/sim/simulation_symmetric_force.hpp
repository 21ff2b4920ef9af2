#pragma once
// The force loop of schemes with an antisymmetric, costly pair force (GIZMO's Riemann flux):
// each pair of two active particles is evaluated once, by its lower-index particle, which adds
// its own side and leaves the partner's share in its work block's share array; every active
// particle then takes the shares of all blocks, in block order. The active leaves are cut into
// a fixed number of contiguous blocks (at least 8, more only with more threads), so the sums do
// not depend on the thread count up to 8 threads or on the schedule. Both sides agree on which
// pairs are in range because separation() is exactly antisymmetric. Included at the end of
// sim/simulation.hpp.
#include "hydro/force_pair_batch.hpp"
#include "sim/simulation.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
std::uint64_t Simulation<S, K>::symmetric_force_stage() {
  const std::size_t blocks = std::max<std::size_t>(8, static_cast<std::size_t>(omp_get_max_threads()));
  if (shares_.size() != blocks) shares_.assign(blocks, std::vector<typename S::PairShare>(parts_.size()));
  // The particle-index range each block's shares reach, so that a particle skips the others.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reach(blocks);
  const std::size_t leaves = active_leaves_.size();
  force_sources_.resize(parts_.size());
  std::uint64_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
  {
#pragma omp for schedule(static)
    for (std::size_t j = 0; j < parts_.size(); ++j) force_sources_[j] = S::force_source(parts_[j]);
    std::vector<LeafHit> hits;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t b = 0; b < blocks; ++b) {
      std::uint32_t lowest = std::numeric_limits<std::uint32_t>::max(), highest = 0;
      for (std::size_t l = b * leaves / blocks; l < (b + 1) * leaves / blocks; ++l) {
        const TreeNode& node = walk_active_leaf(l, WalkKind::symmetric, 1.0, hits);
        for (auto i = node.begin; i < node.end; ++i)
          if (is_active(parts_[i])) pairs += symmetric_force_particle(i, hits, shares_[b], lowest, highest);
      }
      reach[b] = {lowest, highest};
    }
    // (implicit barrier: every share is written)
#pragma omp for schedule(dynamic, 1)
    for (std::size_t l = 0; l < leaves; ++l) {
      const TreeNode& node = tree_.nodes()[active_leaves_[l]];
      for (auto i = node.begin; i < node.end; ++i) {
        Part& p = parts_[i];
        if (!is_active(p)) continue;
        for (std::size_t b = 0; b < blocks; ++b)
          if (i >= reach[b].first && i <= reach[b].second) S::receive_pair(p, shares_[b][i]);
        S::end_force(p);
      }
    }
  }
  return pairs;
}

template <Scheme S, kernels::Kernel K>
template <class Share>
std::uint64_t Simulation<S, K>::symmetric_force_particle(std::uint32_t i, const std::vector<LeafHit>& hits,
                                                         std::vector<Share>& shares, std::uint32_t& lowest,
                                                         std::uint32_t& highest) {
  Part& pi = parts_[i];
  S::force_reset(pi);
  const double hi_inv = 1.0 / pi.h;
  const double Hi2 = supports_[i] * supports_[i];
  // The partners go to the scheme in chunks (hydro/force_pair_batch.hpp), for its SIMD lanes.
  ForcePairBatch batch;
  auto flush = [&] {
    batch.geometry<K>(hi_inv, Hi2);
    S::force_batch(pi, parts_.data(), force_sources_.data(), batch, params_, shares.data());
    batch.n = 0;
  };
  // j evaluates a pair of two active particles with j < i, and leaves i's share.
  auto evaluated_by_j = [&](std::uint32_t j, const PartnerState& pj) { return (pj.end == ti_current_) & (j <= i); };
  const auto pairs = for_each_force_partner(i, hits, evaluated_by_j, [&](std::uint32_t j, const Vec3& dx, double r2) {
    const auto& pj = partners_[j];
    const bool j_active = pj.end == ti_current_;
    lowest = std::min(lowest, j_active ? j : lowest), highest = std::max(highest, j_active ? j : highest);
    batch.add(j, j_active, dx, r2, pj.h_inv);
    if (batch.full()) flush();
  });
  if (batch.n > 0) flush();
  return pairs;
}

}  // namespace arena
