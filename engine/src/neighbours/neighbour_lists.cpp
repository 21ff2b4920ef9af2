#include "neighbours/neighbour_lists.hpp"

#include <omp.h>

#include <algorithm>

namespace arena {

namespace {

// The particles of a leaf's hit leaves, shifted next to it, as separate coordinate arrays: each
// particle of the leaf then screens them all in one vectorised pass (no per-pair image search).
struct Candidates {
  std::vector<double> x, y, z, R;
  std::vector<std::uint32_t> j;
  std::vector<std::uint8_t> inside;

  void gather(const std::vector<LeafHit>& hits, std::span<const Vec3> pos, std::span<const double> H, double scale) {
    x.clear(), y.clear(), z.clear(), R.clear(), j.clear();
    for (const auto& hit : hits)
      for (auto k = hit.begin; k < hit.end; ++k) {
        x.push_back(pos[k].x + hit.shift.x);
        y.push_back(pos[k].y + hit.shift.y);
        z.push_back(pos[k].z + hit.shift.z);
        R.push_back(scale * H[k]);
        j.push_back(k);
      }
    inside.resize(j.size());
  }

  // Appends to `out` every candidate other than i within max(R_i, R_j) of xi, in candidate order.
  void screen(std::uint32_t i, const Vec3& xi, double Ri, std::vector<std::uint32_t>& out) {
    const std::size_t n = j.size();
    for (std::size_t k = 0; k < n; ++k) {
      const double dx = xi.x - x[k], dy = xi.y - y[k], dz = xi.z - z[k];
      const double reach = std::max(Ri, R[k]);
      inside[k] = dx * dx + dy * dy + dz * dz < reach * reach;
    }
    const std::size_t offset = out.size();
    out.resize(offset + n);
    std::size_t count = 0;
    for (std::size_t k = 0; k < n; ++k) {
      out[offset + count] = j[k];
      count += inside[k] & (j[k] != i);
    }
    out.resize(offset + count);
  }
};

}  // namespace

void NeighbourLists::build(const NeighbourTree& tree, std::span<const Vec3> x, std::span<const double> H,
                           double scale) {
  const Box& box = tree.box();
  const auto& leaves = tree.leaves();
  entries_.reset(x.size(), omp_get_max_threads());
  radius_.resize(x.size());
#pragma omp parallel
  {
    const int thread = omp_get_thread_num();
    std::vector<LeafHit> hits;
    Candidates candidates;
    std::vector<std::uint32_t> found;  // one particle's partners before encoding
#pragma omp for schedule(dynamic, 4)
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      const TreeNode& node = tree.nodes()[leaves[l]];
      tree.walk(node.lo, node.hi, scale * node.H_max, WalkKind::symmetric, hits, scale);
      // A leaf reaching half the box has no single image: screen it pair by pair.
      const bool one_image =
          std::none_of(hits.begin(), hits.end(), [](const LeafHit& h) { return h.needs_nearest_image; });
      if (one_image) candidates.gather(hits, x, H, scale);
      for (auto i = node.begin; i < node.end; ++i) {
        const double Ri = scale * H[i];
        radius_[i] = Ri;
        found.clear();
        if (one_image) {
          candidates.screen(i, x[i], Ri, found);
        } else {
          for (const auto& hit : hits)
            for (auto j = hit.begin; j < hit.end; ++j) {
              const double R = std::max(Ri, scale * H[j]);
              if (j != i && norm2(box.nearest(x[i] - x[j])) < R * R) found.push_back(j);
            }
        }
        entries_.put(thread, i, found.data(), found.size());
      }
    }
  }
}

std::size_t NeighbourLists::bytes() const { return entries_.bytes() + radius_.capacity() * sizeof(double); }

}  // namespace arena
