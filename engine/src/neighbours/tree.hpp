#pragma once
// Neighbour finding: an octree over Morton-ordered particles whose leaves hold contiguous ranges.
// Each node keeps the bounding box of its particles and their largest support radius H, so one
// walk per leaf finds every pair within H_i (gather) or within max(H_i, H_j) (symmetric), in open
// and periodic boxes, for any spread of smoothing lengths. Bounding boxes are refitted every step;
// the Morton order is rebuilt only when particles have moved far enough to degrade it.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec3.hpp"

namespace arena {

struct TreeNode {
  Vec3 lo, hi;                       // bounding box of the particles (refitted)
  double H_max = 0;                  // largest support radius of the particles
  std::uint32_t begin = 0, end = 0;  // particle range
  std::int32_t first_child = -1;     // children are contiguous; -1 for a leaf
  std::int32_t num_children = 0;
};

// A leaf found by a walk, with the periodic shift that brings it next to the query.
struct LeafHit {
  std::uint32_t begin, end;
  Vec3 shift;
  bool needs_nearest_image;  // the leaf is too large for one shift: wrap every pair
  Vec3 lo, hi;               // the leaf's bounding box, shifted next to the query
  double H_max;              // largest support in the leaf

  // Squared distance from a point to the (shifted) leaf box: lets each particle of a query skip
  // leaves that the query box reached but the particle's own sphere does not.
  double distance2(const Vec3& x) const {
    if (needs_nearest_image) return 0;
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = std::max({lo[a] - x[a], x[a] - hi[a], 0.0});
      d2 += d * d;
    }
    return d2;
  }
};

enum class WalkKind { gather, symmetric };

class NeighbourTree {
 public:
  static constexpr std::uint32_t leaf_capacity = 24;

  // Morton order of the positions: order[k] is the index of the k-th particle.
  static std::vector<std::uint32_t> morton_order(std::span<const Vec3> x, const Box& box);

  // Builds the nodes over particles already in Morton order (positions in box).
  void build(std::span<const Vec3> x, std::span<const double> H, const Box& box);
  // Recomputes boxes and H_max bottom-up from the current positions and supports.
  void refit(std::span<const Vec3> x, std::span<const double> H);

  // Leaves that may hold partners of any particle in [lo, hi] with support up to `radius`:
  // gather asks dist < radius, symmetric asks dist < max(radius, H_scale * node H_max).
  // `slack` (per node, or empty) widens each node's box by that distance: a bound on how far its
  // particles may have moved since it was fitted (the lazy drift's search for what a step touches).
  void walk(const Vec3& lo, const Vec3& hi, double radius, WalkKind kind, std::vector<LeafHit>& out,
            double H_scale = 1.0, std::span<const double> slack = {}) const;

  // Refits only `leaves` from the current positions and supports, then every inner node from its
  // children (boxes of the other leaves are kept as they were).
  void refit_leaves(std::span<const std::int32_t> leaves, std::span<const Vec3> x, std::span<const double> H);

  const std::vector<TreeNode>& nodes() const { return nodes_; }
  const std::vector<std::int32_t>& leaves() const { return leaves_; }
  const Box& box() const { return box_; }

 private:
  void build_node(std::int32_t index, int level, std::span<const std::uint64_t> keys);
  void refit_node(std::int32_t index, std::span<const Vec3> x, std::span<const double> H);
  void fit_leaf(TreeNode& leaf, std::span<const Vec3> x, std::span<const double> H);
  void fit_inner(TreeNode& node);

  Box box_;
  std::vector<TreeNode> nodes_;
  std::vector<std::int32_t> leaves_;
};

}  // namespace arena
