// ZeroedArray (core/zeroed_array.hpp): value-initialised on creation, zero again after
// release_pages(), and owned by one array at a time when moved.
#include <gtest/gtest.h>

#include <utility>

#include "core/zeroed_array.hpp"

namespace arena {
namespace {

struct Share {  // like the force loop's shares: an aggregate with default member initialisers
  double a = 0;
  double b[3] = {};
  int c = 0;
};

TEST(ZeroedArray, StartsZeroAndIsZeroAgainAfterReleasingItsPages) {
  ZeroedArray<Share> array(200000);  // several pages
  ASSERT_EQ(array.size(), 200000u);
  for (std::size_t i = 0; i < array.size(); i += 999) EXPECT_EQ(array[i].a, 0.0);
  array[0].a = 1, array[123456].b[2] = -2, array[199999].c = 3;
  EXPECT_EQ(array[123456].b[2], -2.0);
  array.release_pages();
  EXPECT_EQ(array[0].a, 0.0);
  EXPECT_EQ(array[123456].b[2], 0.0);
  EXPECT_EQ(array[199999].c, 0);
}

TEST(ZeroedArray, MovesItsPages) {
  ZeroedArray<Share> a(10);
  a[3].c = 7;
  ZeroedArray<Share> b = std::move(a);
  EXPECT_EQ(b[3].c, 7);
  EXPECT_EQ(a.data(), nullptr);
  ZeroedArray<Share> empty;
  EXPECT_EQ(empty.size(), 0u);
}

}  // namespace
}  // namespace arena
