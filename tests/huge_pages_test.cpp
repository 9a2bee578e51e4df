// util/huge_pages.hpp: large buffers start on a huge-page boundary, small ones are
// ordinary allocations, and either holds what is written to it.
#include "util/huge_pages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

namespace matchboost {
namespace {

TEST(HugePageAllocator, LargeBuffersStartOnAHugePageAndKeepTheirContents) {
  const std::size_t n = HugePageAllocator<std::uint16_t>::kThresholdBytes / sizeof(std::uint16_t) + 12345;
  LargeBuffer<std::uint16_t> large(n, 7);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % kHugePageBytes, 0u);
  EXPECT_EQ(large.front(), 7);
  EXPECT_EQ(large.back(), 7);
  std::iota(large.begin(), large.end(), std::uint16_t{0});
  const LargeBuffer<std::uint16_t> copy = large;
  EXPECT_EQ(copy, large);
  EXPECT_EQ(copy[n - 1], static_cast<std::uint16_t>(n - 1));
}

TEST(HugePageAllocator, SmallBuffersAreOrdinaryAllocations) {
  LargeBuffer<double> small(3, 0.5);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(small.data()) % alignof(double), 0u);
  small.push_back(1.5);
  EXPECT_EQ(small.size(), 4u);
  EXPECT_EQ(small[3], 1.5);
  LargeBuffer<double> empty;
  EXPECT_TRUE(empty.empty());
}

}  // namespace
}  // namespace matchboost
