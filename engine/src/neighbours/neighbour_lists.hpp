#pragma once
// Verlet neighbour lists with a skin: per particle i, every j with r_ij < scale * max(H_i, H_j)
// at the build, in tree-walk order. Particles move little per step (GIZMO's steps especially), so
// one build serves many steps: a loop screens ~1.3x its pairs from the list instead of the ~5x
// that the particles of the tree leaves around it amount to. The owner decides validity (see
// covers()); the lists only remember what they were built with.
#include <cstdint>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec3.hpp"
#include "neighbours/tree.hpp"

namespace arena {

class NeighbourLists {
 public:
  // Lists for every particle from the tree over x with supports H (the tree must be refitted to
  // them); entries within scale * max(H_i, H_j), nearest periodic image.
  void build(const NeighbourTree& tree, std::span<const Vec3> x, std::span<const double> H, double scale);

  std::span<const std::uint32_t> of(std::uint32_t i) const {
    const Span s = spans_[i];
    return {chunks_[s.chunk].data() + s.offset, s.count};
  }
  // The list radius of particle i at the build: scale * H_i.
  double radius(std::uint32_t i) const { return radius_[i]; }
  // Every j within R of i (now) is in i's list if R <= reach(i, D) = radius(i) - 2 D, D being
  // the largest displacement of any particle since the build (r_build <= r_now + d_i + d_j).
  double reach(std::uint32_t i, double max_displacement) const { return radius_[i] - 2.0 * max_displacement; }
  bool covers(std::uint32_t i, double R, double max_displacement) const { return R <= reach(i, max_displacement); }

 private:
  struct Span {
    std::uint32_t chunk, offset, count;
  };
  std::vector<std::vector<std::uint32_t>> chunks_;  // one per building thread
  std::vector<Span> spans_;
  std::vector<double> radius_;
};

}  // namespace arena
