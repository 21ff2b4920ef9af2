#pragma once
// The neighbours the density loop found, kept for the gradient loop: it runs on the same
// neighbours (nothing moves and h is fixed in between), so it need not walk the tree again.
// Stored packed (packed_lists.hpp): ~2 bytes a neighbour, not 4, and no per-thread vector
// doubling at the peak of memory (it held 45 MB at once for anarchy-pu's Sod, 73 728 particles).
#include <omp.h>

#include <cstdint>
#include <vector>

#include "hydro/h_solver.hpp"
#include "neighbours/packed_lists.hpp"

namespace arena {

class KeptNeighbours {
 public:
  // Before the density loop (outside its parallel region): drops the kept lists, room for
  // `particles`.
  void resize(std::size_t particles) { lists_.reset(particles, omp_get_max_threads()); }

  // Keeps the entries of i's list inside its support (W > 0). Thread-safe for distinct i.
  void keep(std::uint32_t i, const NeighbourList& list) {
    thread_local std::vector<std::uint32_t> inside;
    inside.resize(list.size());
    const std::uint32_t* j = list.j();
    const double* w = list.w();
    std::uint32_t count = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {  // without a branch: W > 0 is a coin toss near the support
      inside[count] = j[k];
      count += w[k] > 0.0 ? 1 : 0;
    }
    lists_.put(omp_get_thread_num(), i, inside.data(), count);
  }

  // The kept neighbours of particle i, decoded into `out` (returns out.data(); out.size() of them).
  const std::uint32_t* decode(std::uint32_t i, std::vector<std::uint32_t>& out) const {
    const auto list = lists_.of(i);
    out.assign(list.begin(), list.end());
    return out.data();
  }

 private:
  PackedLists lists_;
};

}  // namespace arena
