#pragma once
// Separations, distances and kernel values of a chunk of a particle's neighbours, computed in
// one vectorised loop (the gradient loop's neighbours are known, so only the per-pair sums are
// left scalar).
#include <cmath>
#include <cstdint>

#include "core/box.hpp"
#include "hydro/pair_geometry.hpp"
#include "kernels/kernels.hpp"

namespace arena {

struct GatherColumns {
  static constexpr int capacity = 64;
  alignas(64) double dx[capacity], dy[capacity], dz[capacity], r[capacity];
  alignas(64) double w[capacity], dw_dr[capacity], dw_dh[capacity];

  template <kernels::Kernel K>
  void fill(const Box& box, const Vec3* positions, const Vec3& xi, const std::uint32_t* neighbours, int n,
            double h_inv) {
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const Vec3 s = box.nearest(xi - positions[neighbours[k]]);
      const double rk = std::sqrt(norm2(s));
      const auto W = kernels::evaluate<K>(rk, h_inv);
      dx[k] = s.x, dy[k] = s.y, dz[k] = s.z, r[k] = rk;
      w[k] = W.w, dw_dr[k] = W.dw_dr, dw_dh[k] = W.dw_dh;
    }
  }

  DensityPair pair(int k) const { return DensityPair{Vec3{dx[k], dy[k], dz[k]}, r[k], {w[k], dw_dr[k], dw_dh[k]}}; }
};

}  // namespace arena
