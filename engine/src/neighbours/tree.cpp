#include "neighbours/tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace arena {
namespace {

constexpr int morton_bits = 21;

std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

struct Frame {
  Vec3 origin;
  double scale;  // integer cells per unit length
};

Frame key_frame(std::span<const Vec3> x, const Box& box) {
  Vec3 lo{0, 0, 0};
  double extent = std::max({box.size.x, box.size.y, box.size.z});
  if (!box.periodic && !x.empty()) {
    Vec3 hi = x[0];
    lo = x[0];
    for (const auto& p : x)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-300}) * (1.0 + 1e-12);
  }
  return {lo, static_cast<double>(1u << morton_bits) / extent};
}

std::uint64_t morton_key(const Vec3& p, const Frame& f) {
  constexpr double max_cell = (1u << morton_bits) - 1;
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const double cell = std::clamp(std::floor((p[a] - f.origin[a]) * f.scale), 0.0, max_cell);
    key |= spread_bits(static_cast<std::uint64_t>(cell)) << (2 - a);
  }
  return key;
}

std::vector<std::uint64_t> morton_keys(std::span<const Vec3> x, const Frame& frame) {
  std::vector<std::uint64_t> keys(x.size());
  const auto n = static_cast<std::int64_t>(x.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) keys[i] = morton_key(x[i], frame);
  return keys;
}

}  // namespace

std::vector<std::uint32_t> NeighbourTree::morton_order(std::span<const Vec3> x, const Box& box) {
  const Frame frame = key_frame(x, box);
  const auto keys = morton_keys(x, frame);
  std::vector<std::uint32_t> order(x.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  return order;
}

void NeighbourTree::build(std::span<const Vec3> x, std::span<const double> H, const Box& box) {
  box_ = box;
  const Frame frame = key_frame(x, box);
  const auto keys = morton_keys(x, frame);
  nodes_.clear();
  leaves_.clear();
  nodes_.reserve(2 * x.size() / leaf_capacity + 16);
  nodes_.push_back({});
  nodes_[0].begin = 0;
  nodes_[0].end = static_cast<std::uint32_t>(x.size());
  build_node(0, 0, keys);
  refit(x, H);
}

void NeighbourTree::build_node(std::int32_t index, int level, std::span<const std::uint64_t> keys) {
  const std::uint32_t begin = nodes_[index].begin, end = nodes_[index].end;
  if (end - begin <= leaf_capacity || level >= morton_bits) {
    leaves_.push_back(index);
    return;
  }
  const int shift = 3 * (morton_bits - 1 - level);
  // Split the range by the next octal digit of the (sorted) keys.
  std::uint32_t bounds[9];
  bounds[0] = begin;
  for (int octant = 1; octant <= 8; ++octant) {
    bounds[octant] = static_cast<std::uint32_t>(
        std::partition_point(keys.begin() + bounds[octant - 1], keys.begin() + end,
                             [&](std::uint64_t k) { return static_cast<int>((k >> shift) & 7) < octant; }) -
        keys.begin());
  }
  const auto first = static_cast<std::int32_t>(nodes_.size());
  std::int32_t count = 0;
  for (int octant = 0; octant < 8; ++octant) {
    if (bounds[octant + 1] == bounds[octant]) continue;
    TreeNode child;
    child.begin = bounds[octant];
    child.end = bounds[octant + 1];
    nodes_.push_back(child);
    ++count;
  }
  nodes_[index].first_child = first;
  nodes_[index].num_children = count;
  for (std::int32_t c = 0; c < count; ++c) build_node(first + c, level + 1, keys);
}

void NeighbourTree::refit(std::span<const Vec3> x, std::span<const double> H) {
  if (!nodes_.empty()) refit_node(0, x, H);
}

void NeighbourTree::refit_node(std::int32_t index, std::span<const Vec3> x, std::span<const double> H) {
  TreeNode& node = nodes_[index];
  if (node.first_child < 0) return fit_leaf(node, x, H);
  for (std::int32_t c = 0; c < node.num_children; ++c) refit_node(node.first_child + c, x, H);
  fit_inner(nodes_[index]);
}

void NeighbourTree::fit_leaf(TreeNode& node, std::span<const Vec3> x, std::span<const double> H) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  double H_max = 0;
  for (std::uint32_t i = node.begin; i < node.end; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x[i][a]);
      hi[a] = std::max(hi[a], x[i][a]);
    }
    H_max = std::max(H_max, H[i]);
  }
  node.lo = lo, node.hi = hi, node.H_max = H_max;
}

void NeighbourTree::fit_inner(TreeNode& node) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  double H_max = 0;
  for (std::int32_t c = 0; c < node.num_children; ++c) {
    const TreeNode& child = nodes_[node.first_child + c];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], child.lo[a]);
      hi[a] = std::max(hi[a], child.hi[a]);
    }
    H_max = std::max(H_max, child.H_max);
  }
  node.lo = lo, node.hi = hi, node.H_max = H_max;
}

void NeighbourTree::refit_leaves(std::span<const std::int32_t> leaves, std::span<const Vec3> x,
                                 std::span<const double> H) {
  const auto n = static_cast<std::int64_t>(leaves.size());
#pragma omp parallel for schedule(static) if (n > 256)
  for (std::int64_t k = 0; k < n; ++k) fit_leaf(nodes_[leaves[k]], x, H);
  // Children follow their parent in nodes_ (build_node), so one backward pass refits bottom-up.
  for (auto index = static_cast<std::int64_t>(nodes_.size()) - 1; index >= 0; --index)
    if (nodes_[index].first_child >= 0) fit_inner(nodes_[index]);
}

void NeighbourTree::walk(const Vec3& lo, const Vec3& hi, double radius, WalkKind kind, std::vector<LeafHit>& out,
                         double H_scale, std::span<const double> slack) const {
  out.clear();
  if (nodes_.empty()) return;
  Vec3 centre, half;
  for (int a = 0; a < 3; ++a) {
    centre[a] = 0.5 * (lo[a] + hi[a]);
    half[a] = 0.5 * (hi[a] - lo[a]);
  }
  std::int32_t stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const std::int32_t index = stack[--top];
    const TreeNode& node = nodes_[index];
    const double widen = slack.empty() ? 0.0 : slack[index];
    const double reach = (kind == WalkKind::symmetric ? std::max(radius, H_scale * node.H_max) : radius) + widen;
    double dist2 = 0;
    Vec3 shift;
    double overlap = 0;  // how close the pair of boxes comes to half a period
    for (int a = 0; a < 3; ++a) {
      double d = 0.5 * (node.lo[a] + node.hi[a]) - centre[a];
      const double extent = 0.5 * (node.hi[a] - node.lo[a]) + half[a];
      if (box_.periodic) {
        const double L = box_.size[a];
        if (d > 0.5 * L) {
          d -= L;
          shift[a] = -L;
        } else if (d < -0.5 * L) {
          d += L;
          shift[a] = L;
        }
        overlap = std::max(overlap, (extent + reach) / (0.5 * L));
      }
      const double gap = std::abs(d) - extent;
      if (gap > 0) dist2 += gap * gap;
    }
    if (dist2 >= reach * reach) continue;
    if (node.first_child < 0) {
      out.push_back({node.begin, node.end, shift, overlap >= 1.0, node.lo + shift, node.hi + shift, node.H_max});
    } else {
      for (std::int32_t c = node.num_children - 1; c >= 0; --c) stack[top++] = node.first_child + c;
    }
  }
}

}  // namespace arena
