#pragma once
// Verlet neighbour lists with a skin: per particle i, every j with r_ij < scale * max(H_i, H_j)
// at the build, in tree-walk order. Particles move little per step (GIZMO's steps especially), so
// one build serves many steps: a loop screens ~1.3x its pairs from the list instead of the ~5x
// that the particles of the tree leaves around it amount to. The owner decides validity (see
// covers()); the lists only remember what they were built with.
//
// Memory: an entry is stored as the 16-bit offset j - i (Morton order keeps most partners within
// 32 767 indices of i), or, when it is farther, as an escape word and j's two 16-bit halves. A
// list of ~125 partners (scale 1.3) then takes ~260 bytes instead of 500. The decoded entries are
// the same indices in the same order as uncompressed ones, so no sum depends on the encoding.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec3.hpp"
#include "neighbours/tree.hpp"

namespace arena {

// One particle's list: a forward range of partner indices, decoded on the fly.
class NeighbourList16 {
 public:
  static constexpr std::uint16_t escape = 0x8000;  // offset -32768: j follows in two words

  class iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = std::uint32_t;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = std::uint32_t;
    iterator() = default;
    iterator(const std::uint16_t* w, std::uint32_t base, std::uint32_t left) : w_(w), base_(base), left_(left) {}
    std::uint32_t operator*() const {
      if (*w_ != escape)
        return base_ + static_cast<std::uint32_t>(static_cast<std::int32_t>(static_cast<std::int16_t>(*w_)));
      return static_cast<std::uint32_t>(w_[1]) | static_cast<std::uint32_t>(w_[2]) << 16;
    }
    iterator& operator++() {
      w_ += *w_ == escape ? 3 : 1;
      --left_;
      return *this;
    }
    iterator operator++(int) {
      iterator old = *this;
      ++*this;
      return old;
    }
    // Iterators of one list compare by how many entries remain.
    bool operator==(const iterator& o) const { return left_ == o.left_; }

   private:
    const std::uint16_t* w_ = nullptr;
    std::uint32_t base_ = 0, left_ = 0;
  };

  NeighbourList16(const std::uint16_t* words, std::uint32_t i, std::uint32_t count)
      : words_(words), i_(i), count_(count) {}
  iterator begin() const { return {words_, i_, count_}; }
  iterator end() const { return {words_, i_, 0}; }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }

 private:
  const std::uint16_t* words_;
  std::uint32_t i_, count_;
};

class NeighbourLists {
 public:
  // Lists for every particle from the tree over x with supports H (the tree must be refitted to
  // them); entries within scale * max(H_i, H_j), nearest periodic image.
  void build(const NeighbourTree& tree, std::span<const Vec3> x, std::span<const double> H, double scale);

  NeighbourList16 of(std::uint32_t i) const {
    const Span s = spans_[i];
    return {chunks_[s.chunk].data() + s.offset, i, s.count};
  }
  // Bytes held by the lists (entries, spans and radii), for memory accounting.
  std::size_t bytes() const;
  // The list radius of particle i at the build: scale * H_i.
  double radius(std::uint32_t i) const { return radius_[i]; }
  // Every j within R of i (now) is in i's list if R <= reach(i, D) = radius(i) - 2 D, D being
  // the largest displacement of any particle since the build (r_build <= r_now + d_i + d_j).
  double reach(std::uint32_t i, double max_displacement) const { return radius_[i] - 2.0 * max_displacement; }
  bool covers(std::uint32_t i, double R, double max_displacement) const { return R <= reach(i, max_displacement); }

 private:
  struct Span {
    std::uint32_t chunk, offset, count;  // offset in 16-bit words; count in entries
  };
  std::vector<std::vector<std::uint16_t>> chunks_;  // one per building thread
  std::vector<Span> spans_;
  std::vector<double> radius_;
};

}  // namespace arena
