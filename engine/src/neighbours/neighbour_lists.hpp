#pragma once
// Verlet neighbour lists with a skin: per particle i, every j with r_ij < scale * max(H_i, H_j)
// at the build, in tree-walk order. Particles move little per step (GIZMO's steps especially), so
// one build serves many steps: a loop screens ~1.3x its pairs from the list instead of the ~5x
// that the particles of the tree leaves around it amount to. The owner decides validity (see
// covers()); the lists only remember what they were built with.
//
// Memory: the entries are stored packed, mostly one byte each (packed_lists.hpp). A list of ~125
// partners (scale 1.3; ~110 at the default 1.25) then takes ~150 bytes instead of 500.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec3.hpp"
#include "neighbours/packed_lists.hpp"
#include "neighbours/tree.hpp"

namespace arena {

class NeighbourLists {
 public:
  // Lists for every particle from the tree over x with supports H (the tree must be refitted to
  // them); entries within scale * max(H_i, H_j), nearest periodic image.
  void build(const NeighbourTree& tree, std::span<const Vec3> x, std::span<const double> H, double scale);

  PackedList of(std::uint32_t i) const { return entries_.of(i); }
  // Bytes held by the lists (entries, spans and radii), for memory accounting.
  std::size_t bytes() const;
  // The list radius of particle i at the build: scale * H_i.
  double radius(std::uint32_t i) const { return radius_[i]; }
  // Every j within R of i (now) is in i's list if R <= reach(i, D) = radius(i) - 2 D, D being
  // the largest displacement of any particle since the build (r_build <= r_now + d_i + d_j).
  double reach(std::uint32_t i, double max_displacement) const { return radius_[i] - 2.0 * max_displacement; }
  bool covers(std::uint32_t i, double R, double max_displacement) const { return R <= reach(i, max_displacement); }

 private:
  PackedLists entries_;
  std::vector<double> radius_;
};

}  // namespace arena
