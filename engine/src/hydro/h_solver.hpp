#pragma once
// The smoothing-length solve of docs/physics.md 1.4 (SWIFT runner_do_ghost), shared by every scheme:
// Newton-Raphson on f(h) = h^3 n(h) - eta^3 with a bracket, the [h/2, 2h] clamp, bisection in
// volume when Newton only swaps the bracket ends, the no-neighbour doubling and the h_max cap
// (which keeps the last densities).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/vec3.hpp"
#include "kernels/kernels.hpp"

namespace arena {

// A particle's gathered neighbours, as columns (one array per field): the h solve's kernel
// evaluations run over them in SIMD lanes (number_density), and only the sums stay scalar, in
// the entries' order. The storage keeps its largest size, so that a gather writes each
// candidate's slot first and then keeps it or not, without a branch per candidate (about one
// candidate in five or six falls outside the radius, at random). A gather leaves the kernel
// values unset: number_density sets them.
class NeighbourList {
 public:
  void clear() { size_ = 0; }
  // Room for `extra` entries after the kept ones (from index size()); the columns' pointers
  // stay valid until the next call.
  void room(std::size_t extra) {
    if (size_ + extra <= capacity_) return;
    capacity_ = std::max(2 * capacity_, size_ + extra);
    for (auto* column : {&dx_, &dy_, &dz_, &r_, &w_, &dw_dr_, &dw_dh_}) column->resize(capacity_);
    j_.resize(capacity_);
  }
  void keep(std::size_t count) { size_ += count; }
  std::size_t size() const { return size_; }
  // One entry at the end (tests and single additions).
  void push(std::uint32_t j, const Vec3& dx, double r) {
    room(1);
    j_[size_] = j, dx_[size_] = dx.x, dy_[size_] = dx.y, dz_[size_] = dx.z, r_[size_] = r;
    keep(1);
  }

  // The columns: neighbour index, x_i - x_j, r, and the kernel values at the h of the latest
  // number-density evaluation (0 beyond H).
  std::uint32_t* j() { return j_.data(); }
  double* dx() { return dx_.data(); }
  double* dy() { return dy_.data(); }
  double* dz() { return dz_.data(); }
  double* r() { return r_.data(); }
  double* w() { return w_.data(); }
  double* dw_dr() { return dw_dr_.data(); }
  double* dw_dh() { return dw_dh_.data(); }
  const std::uint32_t* j() const { return j_.data(); }
  const double* r() const { return r_.data(); }
  const double* w() const { return w_.data(); }

  std::uint32_t neighbour(std::size_t k) const { return j_[k]; }
  Vec3 separation(std::size_t k) const { return Vec3{dx_[k], dy_[k], dz_[k]}; }
  double distance(std::size_t k) const { return r_[k]; }
  kernels::KernelValue W(std::size_t k) const { return {w_[k], dw_dr_[k], dw_dh_[k]}; }

 private:
  std::vector<std::uint32_t> j_;
  std::vector<double> dx_, dy_, dz_, r_, w_, dw_dr_, dw_dh_;
  std::size_t size_ = 0, capacity_ = 0;
};

struct HSolverParams {
  double eta = 1.2348;
  double tolerance = 1e-4;
  double h_max = std::numeric_limits<double>::infinity();
  double h_min = 0;
  int max_iterations = 30;
};

struct HSolveResult {
  double h;
  double n, dn_dh;  // number density and its h-derivative at density_h, self term included
  // h within the grad-h guard's margin of h_max (h > 0.9999 h_max, docs/physics.md 1.5): capped
  // there, or converged just below it. The schemes switch their grad-h terms off.
  bool at_h_max;
  bool converged;
  int iterations;
  // The h at which n, dn/dh and the entries' kernel values were evaluated: h itself, except when
  // the iteration jumped to h_max, which keeps the densities of the previous h (docs/physics.md
  // 1.4 step 7, SWIFT's runner_do_ghost) instead of recomputing them there.
  double density_h;
};

// The grad-h guard's margin below h_max (docs/physics.md 1.5, SWIFT@HEAD's 0.9999 h_max).
constexpr double h_max_guard = 0.9999;

// Number density n(h) and dn/dh over the entries within H = gamma h, with the self term.
// `neighbour_sum` receives the sum over j != i alone (the no-neighbour test). The kernel values
// stay in the entries, so the scheme's density sums at the converged h need not recompute them.
template <kernels::Kernel K>
inline void number_density(NeighbourList& list, double h, double& n, double& dn_dh, double& neighbour_sum) {
  const double h_inv = 1.0 / h;
  const std::size_t count = list.size();
  const double* r = list.r();
  double *w = list.w(), *dw_dr = list.dw_dr(), *dw_dh = list.dw_dh();
#pragma omp simd
  for (std::size_t k = 0; k < count; ++k) {
    const auto W = kernels::evaluate<K>(r[k], h_inv);
    w[k] = W.w, dw_dr[k] = W.dw_dr, dw_dh[k] = W.dw_dh;
  }
  double sum = 0, dsum = 0;  // in the entries' order: the same bits whatever the lanes
  for (std::size_t k = 0; k < count; ++k) {
    sum += w[k];
    dsum += dw_dh[k];
  }
  const double w0 = kernels::self_value<K>(h_inv);
  neighbour_sum = sum;
  n = w0 + sum;
  dn_dh = dsum - 3.0 * w0 * h_inv;
}

// Solves for h. `ensure_radius(R)` must make `list` hold every neighbour within R (the engine
// re-collects with a margin when the support outgrows what it gathered). `correction` scales n
// and dn/dh (GIZMO's w_corr; 1 for SPH).
template <kernels::Kernel K, class EnsureRadius>
HSolveResult solve_smoothing_length(double h, NeighbourList& list, const HSolverParams& params,
                                    EnsureRadius&& ensure_radius, double correction = 1.0) {
  const double target = params.eta * params.eta * params.eta;
  double left = 0, right = params.h_max;
  h = std::clamp(h, params.h_min > 0 ? params.h_min : 0.0, params.h_max);
  double n = 0, dn_dh = 0;
  for (int iteration = 1; iteration <= params.max_iterations; ++iteration) {
    const double h_evaluated = h;
    ensure_radius(K::gamma * h);
    double neighbour_sum;
    number_density<K>(list, h, n, dn_dh, neighbour_sum);
    n *= correction;
    dn_dh *= correction;
    const double h3 = h * h * h;
    double h_new;
    if (neighbour_sum < 1e-5 * kernels::self_value<K>(1.0 / h)) {
      h_new = 2.0 * h;  // no neighbours: grow, no bracket update
    } else {
      const double f = h3 * n - target;
      if (f < 0) left = std::max(left, h);
      if (f > 0) right = std::min(right, h);
      if (h >= params.h_max && f < 0) return {h, n, dn_dh, true, true, iteration, h};
      const double f_prime = h3 * dn_dh + 3.0 * h * h * n;
      h_new = f_prime != 0 ? h - f / f_prime : h;
      h_new = std::clamp(h_new, 0.5 * h, 2.0 * h);
      h_new = std::clamp(h_new, left, std::max(left, right));
    }
    if (std::abs(h_new - h) <= params.tolerance * h)
      return {h, n, dn_dh, h > h_max_guard * params.h_max, true, iteration, h};
    if ((h_new == left && h == right) || (h_new == right && h == left))
      h = std::cbrt(0.5 * (left * left * left + right * right * right));
    else
      h = h_new;
    if (params.h_min > 0 && h < params.h_min) h = params.h_min;
    if (h >= params.h_max) {
      // Accept h_max with the densities (and the entries' kernel values) of the h just
      // evaluated, as SWIFT does: no re-evaluation at h_max.
      return {params.h_max, n, dn_dh, true, true, iteration, h_evaluated};
    }
  }
  return {h, n, dn_dh, false, false, params.max_iterations, h};
}

}  // namespace arena
