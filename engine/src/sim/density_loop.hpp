#pragma once
// DensityLoop<S, K>: the density loop with the smoothing-length solve (docs/physics.md 1.4, 1.5)
// and, for schemes with one (ANARCHY-PU, GIZMO), the gradient loop on the same neighbours. It
// owns what passes between the two: the kept neighbours and the packed gradient sources.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "diagnostics/format_number.hpp"
#include "diagnostics/run_summary.hpp"
#include "hydro/gather_columns.hpp"
#include "hydro/h_solver.hpp"
#include "hydro/scheme_concept.hpp"
#include "neighbours/kept_neighbours.hpp"
#include "neighbours/neighbour_search.hpp"
#include "time/stepper.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
class DensityLoop {
 public:
  using Part = typename S::Part;
  using Search = NeighbourSearch<Part, K>;

  // h and the density sums of the active particles (or of `only`, in order); throws
  // NumericalError when a solve does not converge. The caller has chosen the neighbour source for
  // margin 1. Returns the particles whose solve reached beyond the leaves drifted for this step
  // (lazy drift): their h is left as it was, for the caller to drift more and run them again.
  std::vector<std::uint32_t> run(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
                                 const HSolverParams& solver, RunSummary& summary,
                                 const std::vector<std::uint32_t>* only = nullptr) {
    const auto start = omp_get_wtime();
    std::atomic<std::uint64_t> failed_id{0};
    std::uint64_t pairs = 0, iterations = 0;
    if constexpr (S::has_gradient_loop)
      if (!only) kept_.resize(parts.size());
    const auto& leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
    std::vector<std::uint32_t> again;
    const std::size_t units = only ? only->size() : leaves.size();
#pragma omp parallel reduction(+ : pairs, iterations)
    {
      std::vector<LeafHit> hits, own_hits;
      NeighbourList list;
      std::vector<std::uint32_t> mine;
      // One particle's solve; false when its gathers reached beyond what is drifted.
      // `leaf_reach`: the radius of the walk of i's leaf into `leaf_hits`. A wider gather that
      // stays within it takes the leaf's hits too: they hold every leaf a walk for i alone would
      // find (i lies in the leaf's box of active particles), in the same order, and the leaves
      // within that reach were drifted for this step (touched_leaves covers it).
      auto solve = [&](std::uint32_t i, const std::vector<LeafHit>* leaf_hits, double leaf_reach) {
        Part& p = parts[i];
        double gathered = search.first_gather_radius(i);
        bool complete = search.gather(i, gathered, leaf_hits, own_hits, list);
        auto ensure_radius = [&](double H) {
          if (H <= gathered) return;
          gathered = Search::search_margin * H;
          const bool leaf_serves = leaf_hits && gathered <= leaf_reach;
          complete = search.gather(i, gathered, leaf_serves ? leaf_hits : nullptr, own_hits, list) && complete;
        };
        const auto result = solve_smoothing_length<K>(p.h, list, solver, ensure_radius);
        if (!complete) return false;
        if (!result.converged) failed_id = p.id;
        iterations += result.iterations;
        p.h = result.h;
        pairs += accumulate_density(parts, p, list, {result.n, result.dn_dh, result.at_h_max, result.density_h});
        // GIZMO (docs/physics.md 2.5): while cond(E) > 100 and w_corr > 0.5, w_corr *= 0.9 and solve
        // again with n multiplied by w_corr (w_corr is 1 at the first solve: reset at every kick).
        if constexpr (requires { S::reduce_w_corr(p); })
          while (S::reduce_w_corr(p)) {
            const auto again_result =
                solve_smoothing_length<K>(p.h, list, solver, ensure_radius, S::smoothing_length_correction(p));
            if (!again_result.converged) failed_id = p.id;
            iterations += again_result.iterations;
            p.h = again_result.h;
            pairs += accumulate_density(
                parts, p, list, {again_result.n, again_result.dn_dh, again_result.at_h_max, again_result.density_h});
          }
        if constexpr (S::has_gradient_loop) kept_.keep(i, list);
        return true;
      };
#pragma omp for schedule(dynamic, 1)
      for (std::size_t u = 0; u < units; ++u) {
        if (only) {
          if (!solve((*only)[u], nullptr, 0.0)) mine.push_back((*only)[u]);
          continue;
        }
        double reach = 0;
        const TreeNode& node = search.walk_leaf(nodes[leaves[u]], parts, stepper.now(), WalkKind::gather,
                                                Search::search_margin, hits, &reach);
        for (auto i = node.begin; i < node.end; ++i)
          if (stepper.is_active(parts[i]) && !solve(i, &hits, reach)) mine.push_back(i);
      }
#pragma omp critical
      again.insert(again.end(), mine.begin(), mine.end());
    }
    std::sort(again.begin(), again.end());  // threads found them in no fixed order
    if (failed_id)
      throw NumericalError("h solver: particle " + std::to_string(failed_id.load()) + " did not converge in " +
                           std::to_string(solver.max_iterations) +
                           " iterations at t = " + format_number(stepper.time()));
    summary.density_pairs += pairs;
    summary.h_iterations += iterations;
    summary.phases["density"] += omp_get_wtime() - start;
    return again;
  }

  // The gradient sums of the active particles over the neighbours the density loop kept (after
  // the refit that follows the h solve). `params`: for a scheme whose gradient_finish takes them
  // (GIZMO's cell limiter).
  void gradient(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
                const typename S::Params& params, RunSummary& summary) requires S::has_gradient_loop {
    const auto start = omp_get_wtime();
    const auto& leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
    // With a quarter or more of the particles active, every particle's source is packed first
    // (each is read by ~60 active neighbours); with fewer, the pairs read the neighbour's source
    // straight from its particle: marking the needed sources first decoded every kept list twice
    // and scanned all N each step (Sedov 32^3 anarchy-pu: gradient 0.30 s at 71dbd38, 0.46 s with
    // the marking; bench/issue19_results.md, session 16). The same values either way.
    const bool all = 4 * stepper.active_count() >= parts.size();
    if (all) gradient_sources_.resize(parts.size());
    const auto n = static_cast<std::int64_t>(parts.size());
#pragma omp parallel
    {
      GatherColumns columns;
      std::vector<std::uint32_t> kept;
      if (all) {
#pragma omp for schedule(static)
        for (std::int64_t j = 0; j < n; ++j) gradient_sources_[j] = S::gradient_source(parts[j]);
      }
#pragma omp for schedule(dynamic, 1)
      for (std::size_t l = 0; l < leaves.size(); ++l) {
        const TreeNode& node = nodes[leaves[l]];
        for (auto i = node.begin; i < node.end; ++i) {
          Part& pi = parts[i];
          if (!stepper.is_active(pi)) continue;
          const double h_inv = 1.0 / pi.h;
          auto sums = S::gradient_begin(pi);
          const auto* neighbours = kept_.decode(i, kept);
          const auto count = static_cast<std::uint32_t>(kept.size());
          for (std::uint32_t first = 0; first < count; first += GatherColumns::capacity) {
            const int m = static_cast<int>(std::min<std::uint32_t>(GatherColumns::capacity, count - first));
            columns.fill<K>(search.box(), search.positions(), search.position(i), neighbours + first, m, h_inv);
            if (all)
              for (int k = 0; k < m; ++k)
                S::gradient_pair(sums, pi, gradient_sources_[neighbours[first + k]], columns.pair(k));
            else
              for (int k = 0; k < m; ++k)
                S::gradient_pair(sums, pi, S::gradient_source(parts[neighbours[first + k]]), columns.pair(k));
          }
          if constexpr (requires { S::gradient_finish(pi, sums, params); })
            S::gradient_finish(pi, sums, params);
          else
            S::gradient_finish(pi, sums);
        }
      }
    }
    summary.phases["gradient"] += omp_get_wtime() - start;
  }

 private:
  // The scheme's density sums at the solved h, from the kernel values the solve left in `list`.
  static std::uint64_t accumulate_density(const std::vector<Part>& parts, Part& p, const NeighbourList& list,
                                          const DensityContext& ctx) {
    // The self term at the h of the neighbours' kernel values (h_max keeps the last densities).
    const double h_inv = 1.0 / (ctx.density_h > 0 ? ctx.density_h : p.h);
    const double w0 = kernels::self_value<K>(h_inv);
    const double dw0_dh = -3.0 * w0 * h_inv;
    thread_local std::vector<std::uint32_t> inside;  // the entries within H, found without a branch
    const std::size_t count = list.size();
    inside.resize(count);
    const double* w = list.w();
    std::size_t pairs = 0;
    for (std::size_t k = 0; k < count; ++k) {
      inside[pairs] = static_cast<std::uint32_t>(k);
      pairs += w[k] == 0.0 ? 0 : 1;
    }
    if constexpr (requires { S::density_begin(p, w0, dw0_dh); }) {  // SPH: sums in locals, with the partner
      auto sums = S::density_begin(p, w0, dw0_dh);
      for (std::size_t c = 0; c < pairs; ++c) {
        const std::size_t k = inside[c];
        S::density_pair(sums, p, parts[list.neighbour(k)],
                        DensityPair{list.separation(k), list.distance(k), list.W(k)});
      }
      S::density_finish(p, sums, ctx);
    } else {
      S::density_reset(p);
      S::density_self(p, w0, dw0_dh);
      if constexpr (requires { typename S::DensitySums; }) {  // sums in locals, for schemes that need no partner
        auto sums = S::density_sums_begin(p);
        for (std::size_t c = 0; c < pairs; ++c) {
          const std::size_t k = inside[c];
          S::density_pair(sums, DensityPair{list.separation(k), list.distance(k), list.W(k)});
        }
        S::density_sums_end(p, sums);
      } else {
        for (std::size_t c = 0; c < pairs; ++c) {
          const std::size_t k = inside[c];
          S::density_pair(p, parts[list.neighbour(k)], DensityPair{list.separation(k), list.distance(k), list.W(k)});
        }
      }
      S::density_finish(p, ctx);
    }
    return pairs;
  }

  KeptNeighbours kept_;                                // from the density loop, for the gradient loop
  std::vector<GradientSourceOf<S>> gradient_sources_;  // per particle: filled as the gradient loop starts (many active)
};

}  // namespace arena
