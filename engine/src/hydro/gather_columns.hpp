#pragma once
// Separations, distances and kernel values of a chunk of a particle's neighbours, computed in
// one vectorised loop (the gradient loop's neighbours are known, so only the per-pair sums are
// left scalar). The values equal those of box.nearest and kernels::evaluate.
#include <cmath>
#include <cstdint>
#include <limits>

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
    // An open box never shifts: half a period of infinity.
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double Lx = box.size.x, Ly = box.size.y, Lz = box.size.z;
    const double hx = box.periodic ? 0.5 * Lx : inf, hy = box.periodic ? 0.5 * Ly : inf;
    const double hz = box.periodic ? 0.5 * Lz : inf;
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const Vec3& xj = positions[neighbours[k]];
      const double ax = xi.x - xj.x, ay = xi.y - xj.y, az = xi.z - xj.z;
      const double sx = ax > hx ? ax - Lx : (ax < -hx ? ax + Lx : ax);
      const double sy = ay > hy ? ay - Ly : (ay < -hy ? ay + Ly : ay);
      const double sz = az > hz ? az - Lz : (az < -hz ? az + Lz : az);
      const double rk = std::sqrt(sx * sx + sy * sy + sz * sz);
      const auto W = kernels::evaluate<K>(rk, h_inv);
      dx[k] = sx, dy[k] = sy, dz[k] = sz, r[k] = rk;
      w[k] = W.w, dw_dr[k] = W.dw_dr, dw_dh[k] = W.dw_dh;
    }
  }

  DensityPair pair(int k) const { return DensityPair{Vec3{dx[k], dy[k], dz[k]}, r[k], {w[k], dw_dr[k], dw_dh[k]}}; }
};

}  // namespace arena
