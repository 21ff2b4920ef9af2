// PackedLists (neighbours/packed_lists.hpp): every list reads back as written, in order, whatever
// the steps between entries (each form and its edges), the list lengths (longer than a block) or
// the threads writing at once, and again after a reset reuses the blocks; read one at a time or
// in bulk (decode_into).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "neighbours/packed_lists.hpp"

namespace arena {
namespace {

// Deterministic lists for n particles: mostly small steps from the entry before, some at the
// edges of the one- and two-byte forms, some far (the four-byte form).
std::vector<std::vector<std::uint32_t>> lists_for(std::uint32_t n, unsigned seed) {
  std::mt19937 rng(seed);
  constexpr std::int64_t edges[] = {63, 64, 8191, 8192, -63, -64, -8191, -8192, 0};
  constexpr std::int64_t top = std::int64_t{1} << 32;
  std::vector<std::vector<std::uint32_t>> lists(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::size_t length = i % 97 == 0 ? 140000 + rng() % 1000 : rng() % 200;  // a few longer than a block
    std::int64_t j = i;
    for (std::size_t k = 0; k < length; ++k) {
      const auto r = rng() % 10;
      if (r < 7)
        j += static_cast<std::int64_t>(rng() % 21) - 10;
      else if (r == 7)
        j += edges[rng() % std::size(edges)];
      else
        j = static_cast<std::int64_t>(rng()) * 2 % top;  // anywhere in 32 bits
      j = std::clamp<std::int64_t>(j, 0, top - 1);
      lists[i].push_back(static_cast<std::uint32_t>(j));
    }
  }
  return lists;
}

void check(const PackedLists& packed, const std::vector<std::vector<std::uint32_t>>& lists) {
  for (std::uint32_t i = 0; i < lists.size(); ++i) {
    const auto list = packed.of(i);
    ASSERT_EQ(list.size(), lists[i].size()) << "particle " << i;
    EXPECT_EQ(std::vector<std::uint32_t>(list.begin(), list.end()), lists[i]) << "particle " << i;
    std::vector<std::uint32_t> bulk(list.size());  // the loops' bulk read
    list.decode_into(bulk.data());
    EXPECT_EQ(bulk, lists[i]) << "particle " << i << ", decode_into";
  }
}

TEST(PackedLists, ReadBackAsWrittenFromManyThreads) {
  PackedLists packed;
  for (const unsigned seed : {1u, 2u}) {  // the second build reuses the first one's blocks
    const auto lists = lists_for(seed == 1 ? 3000 : 2500, seed);
    packed.reset(lists.size(), 4);
#pragma omp parallel for num_threads(4) schedule(dynamic, 7)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(lists.size()); ++i)
      packed.put(omp_get_thread_num(), static_cast<std::uint32_t>(i), lists[i].data(), lists[i].size());
    check(packed, lists);
  }
}

TEST(PackedLists, ALaterPutReplacesAListAndEmptyListsAreEmpty) {
  PackedLists packed;
  packed.reset(3, 1);
  const std::vector<std::uint32_t> first{5, 100000}, second{1};
  packed.put(0, 1, first.data(), first.size());
  packed.put(0, 1, second.data(), second.size());
  EXPECT_TRUE(packed.of(0).empty());
  EXPECT_EQ(std::vector<std::uint32_t>(packed.of(1).begin(), packed.of(1).end()), second);
  EXPECT_TRUE(packed.of(2).empty());
}

}  // namespace
}  // namespace arena
