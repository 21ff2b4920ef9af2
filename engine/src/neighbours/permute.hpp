#pragma once
// Reorders an array in place by a permutation: after the call v[k] holds what v[order[k]] held.
// The tree rebuild sorts the particles into Morton order this way instead of through a sorted
// copy, which for 262 144 particles of ~300 bytes was a fresh 78 MB array per rebuild (zeroed,
// page-faulted, then copied: most of the rebuild's time) and a second copy of every particle at
// the peak of memory. Cycle by cycle, one element is held aside; the result is the copy's, bit
// for bit.
#include <cstdint>
#include <utility>
#include <vector>

namespace arena {

template <class T>
void permute_in_place(std::vector<T>& v, std::vector<std::uint32_t> order) {
  constexpr std::uint32_t done = UINT32_MAX;
  for (std::uint32_t start = 0; start < order.size(); ++start) {
    if (order[start] == done) continue;
    if (order[start] == start) {
      order[start] = done;
      continue;
    }
    T held = std::move(v[start]);
    std::uint32_t k = start;
    while (order[k] != start) {
      const std::uint32_t from = order[k];
      v[k] = std::move(v[from]);
      order[k] = done;
      k = from;
    }
    v[k] = std::move(held);
    order[k] = done;
  }
}

}  // namespace arena
