#pragma once
// The simulation domain: a rectangular box starting at the origin, periodic or open.
#include <cmath>

#include "core/vec3.hpp"

namespace arena {

struct Box {
  Vec3 size{1, 1, 1};
  bool periodic = true;

  // Nearest periodic image of the separation of two positions inside the box (identity in an
  // open box).
  Vec3 nearest(Vec3 dx) const {
    if (!periodic) return dx;
    for (int a = 0; a < 3; ++a) {
      // Positions lie in [0, L): one conditional shift per axis suffices (cheaper than rounding).
      if (dx[a] > 0.5 * size[a]) dx[a] -= size[a];
      else if (dx[a] < -0.5 * size[a]) dx[a] += size[a];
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
