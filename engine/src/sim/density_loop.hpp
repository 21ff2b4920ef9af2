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

  // h and the density sums of the active particles; throws NumericalError when a solve does not
  // converge. The caller has chosen the neighbour source for margin 1.
  void run(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper, const HSolverParams& solver,
           RunSummary& summary) {
    const auto start = omp_get_wtime();
    std::atomic<std::uint64_t> failed_id{0};
    std::uint64_t pairs = 0, iterations = 0;
    if constexpr (S::has_gradient_loop) kept_.resize(parts.size());
    const auto& leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
#pragma omp parallel reduction(+ : pairs, iterations)
    {
      std::vector<LeafHit> hits, own_hits;
      NeighbourList list;
      if constexpr (S::has_gradient_loop) kept_.clear_thread();
#pragma omp for schedule(dynamic, 1)
      for (std::size_t l = 0; l < leaves.size(); ++l) {
        const TreeNode& node =
            search.walk_leaf(nodes[leaves[l]], parts, stepper.now(), WalkKind::gather, Search::search_margin, hits);
        for (auto i = node.begin; i < node.end; ++i) {
          Part& p = parts[i];
          if (!stepper.is_active(p)) continue;
          double gathered = search.first_gather_radius(i);
          search.gather(i, gathered, &hits, own_hits, list);
          auto ensure_radius = [&](double H) {
            if (H <= gathered) return;
            gathered = Search::search_margin * H;
            search.gather(i, gathered, nullptr, own_hits, list);
          };
          const auto result = solve_smoothing_length<K>(p.h, list, solver, ensure_radius);
          if (!result.converged) failed_id = p.id;
          iterations += result.iterations;
          p.h = result.h;
          pairs += accumulate_density(parts, p, list, {result.n, result.dn_dh, result.at_h_max, result.density_h});
          // GIZMO (docs/physics.md 2.5): while cond(E) > 100 and w_corr > 0.5, w_corr *= 0.9 and solve
          // again with n multiplied by w_corr (w_corr is 1 at the first solve: reset at every kick).
          if constexpr (requires { S::reduce_w_corr(p); })
            while (S::reduce_w_corr(p)) {
              const auto again =
                  solve_smoothing_length<K>(p.h, list, solver, ensure_radius, S::smoothing_length_correction(p));
              if (!again.converged) failed_id = p.id;
              iterations += again.iterations;
              p.h = again.h;
              pairs += accumulate_density(parts, p, list, {again.n, again.dn_dh, again.at_h_max, again.density_h});
            }
          if constexpr (S::has_gradient_loop) kept_.keep(i, list);
        }
      }
    }
    if (failed_id)
      throw NumericalError("h solver: particle " + std::to_string(failed_id.load()) + " did not converge in " +
                           std::to_string(solver.max_iterations) +
                           " iterations at t = " + format_number(stepper.time()));
    summary.density_pairs += pairs;
    summary.h_iterations += iterations;
    summary.phases["density"] += omp_get_wtime() - start;
  }

  // The gradient sums of the active particles over the neighbours the density loop kept (after
  // the refit that follows the h solve).
  void gradient(std::vector<Part>& parts, const Search& search, const Stepper<S, K>& stepper,
                RunSummary& summary) requires S::has_gradient_loop {
    const auto start = omp_get_wtime();
    gradient_sources_.resize(parts.size());
    const auto& leaves = stepper.active_leaves();
    const auto& nodes = search.tree().nodes();
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (std::size_t j = 0; j < parts.size(); ++j) gradient_sources_[j] = S::gradient_source(parts[j]);
      GatherColumns columns;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t l = 0; l < leaves.size(); ++l) {
        const TreeNode& node = nodes[leaves[l]];
        for (auto i = node.begin; i < node.end; ++i) {
          Part& pi = parts[i];
          if (!stepper.is_active(pi)) continue;
          const double h_inv = 1.0 / pi.h;
          auto sums = S::gradient_begin(pi);
          const auto count = kept_.count(i);
          const auto* neighbours = kept_.begin(i);
          for (std::uint32_t first = 0; first < count; first += GatherColumns::capacity) {
            const int m = static_cast<int>(std::min<std::uint32_t>(GatherColumns::capacity, count - first));
            columns.fill<K>(search.box(), search.positions(), search.position(i), neighbours + first, m, h_inv);
            for (int k = 0; k < m; ++k)
              S::gradient_pair(sums, pi, gradient_sources_[neighbours[first + k]], columns.pair(k));
          }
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
      S::density_pair(p, parts[e.j], DensityPair{e.dx, e.r, e.W});
    }
    S::density_finish(p, ctx);
    return pairs;
  }

  KeptNeighbours kept_;                                // from the density loop, for the gradient loop
  std::vector<GradientSourceOf<S>> gradient_sources_;  // per particle: filled as the gradient loop starts
};

}  // namespace arena
