#pragma once
// The simulation domain: a rectangular box starting at the origin, periodic or open.
#include <cmath>
#include <limits>

#include "core/vec3.hpp"

namespace arena {

struct Box {
  Vec3 size{1, 1, 1};
  bool periodic = true;

  // Nearest periodic image of the separation of two positions (identity in an open box). The
  // positions lie within a fraction of a period of [0, L) (the neighbour tree keeps particles
  // that wrapped since its build unwrapped), so one conditional shift per axis suffices; it is
  // written as selects because neighbour loops call it per pair and the sign is unpredictable.
  // An open box is a box whose half period is infinite (no shift), which keeps this branch-free
  // in SIMD lanes too (hydro/gather_columns.hpp).
  [[gnu::always_inline]] Vec3 nearest(Vec3 dx) const {
    constexpr double no_period = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const double L = size[a], d = dx[a], half = periodic ? 0.5 * L : no_period;
      dx[a] = d > half ? d - L : (d < -half ? d + L : d);
    }
    return dx;
  }
  // Wraps a position into [0, size) in a periodic box; returns true if it moved.
  bool wrap(Vec3& x) const {
    if (!periodic) return false;
    bool moved = false;
    for (int a = 0; a < 3; ++a) {
      if (x[a] < 0.0 || x[a] >= size[a]) {
        x[a] -= size[a] * std::floor(x[a] / size[a]);
        if (x[a] >= size[a]) x[a] = 0.0;  // rounding of a tiny negative coordinate
        moved = true;
      }
    }
    return moved;
  }
  bool inside(const Vec3& x) const {
    for (int a = 0; a < 3; ++a)
      if (!(x[a] >= 0.0 && x[a] < size[a])) return false;
    return true;
  }
};

}  // namespace arena
