#pragma once
// The neighbours the density loop found, kept for the gradient loop: it runs on the same
// neighbours (nothing moves and h is fixed in between), so it need not walk the tree again. Per
// thread one buffer of indices, per particle its span in one of them.
#include <omp.h>

#include <cstdint>
#include <vector>

#include "hydro/h_solver.hpp"

namespace arena {

class KeptNeighbours {
 public:
  // Before the density loop: room for `particles` spans; call clear_thread() in each thread.
  void resize(std::size_t particles) {
    buffers_.resize(omp_get_max_threads());
    spans_.resize(particles);
  }
  void clear_thread() { buffers_[omp_get_thread_num()].clear(); }

  // Keeps the entries of i's list inside its support (W > 0).
  void keep(std::uint32_t i, const NeighbourList& list) {
    const int thread = omp_get_thread_num();
    auto& buffer = buffers_[thread];
    const auto offset = static_cast<std::uint32_t>(buffer.size());
    buffer.resize(offset + list.size());
    std::uint32_t count = 0;
    for (const auto& e : list) {  // without a branch: W > 0 is a coin toss near the support
      buffer[offset + count] = e.j;
      count += e.W.w > 0.0 ? 1 : 0;
    }
    buffer.resize(offset + count);
    spans_[i] = {static_cast<std::uint32_t>(thread), offset, count};
  }

  // The kept neighbours of particle i: count indices from begin(i).
  const std::uint32_t* begin(std::uint32_t i) const { return buffers_[spans_[i].thread].data() + spans_[i].offset; }
  std::uint32_t count(std::uint32_t i) const { return spans_[i].count; }

 private:
  struct Span {
    std::uint32_t thread = 0, offset = 0, count = 0;
  };
  std::vector<std::vector<std::uint32_t>> buffers_;  // per thread
  std::vector<Span> spans_;                          // per particle
};

}  // namespace arena
