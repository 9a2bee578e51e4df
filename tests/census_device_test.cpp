// The census transform and cost on the Vulkan device (host/sgm/census_device.hpp) against
// the reference, bit for bit: odd sizes, windows from 1 x 1 to the 64-bit 13 x 5, negative
// d_min, more disparities than columns, and volumes split into bands.
#include "host/sgm/census_device.hpp"
#include "kernels_ref/census.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace matchboost {
namespace {

std::vector<std::uint8_t> random_grey(int w, int h, std::uint64_t seed, int range) {
  testing::Random random(seed);
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::uint8_t& g : grey) g = static_cast<std::uint8_t>(random.uniform(0, range));
  return grey;
}

std::vector<std::uint8_t> reference(const std::vector<std::uint8_t>& l, const std::vector<std::uint8_t>& r, int w, int h,
                                    const CensusWindow& window, int d_min, int D) {
  return census_cost_volume(census_transform(l, w, h, window), census_transform(r, w, h, window), w, h, d_min, D);
}

class CensusDevice : public testing::VulkanTest {};

TEST_F(CensusDevice, EqualsTheReferenceBitForBitOnEveryShapeAndWindow) {
  for (const auto& [w, h, ww, wh, d_min, D] :
       {std::tuple{37, 23, 9, 7, 0, 17}, std::tuple{13, 1, 3, 3, -4, 9}, std::tuple{1, 19, 5, 5, 0, 3},
        std::tuple{6, 9, 9, 7, 0, 20}, std::tuple{31, 12, 13, 5, -2, 7}, std::tuple{10, 10, 1, 1, 0, 4},
        std::tuple{64, 33, 9, 7, 3, 64}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " window " + std::to_string(ww) + "x" + std::to_string(wh));
    const CensusWindow window{ww, wh};
    // Few grey levels: many ties with the centre, which must not set a bit.
    const auto left = random_grey(w, h, static_cast<std::uint64_t>(w * 7 + h), 6);
    const auto right = random_grey(w, h, static_cast<std::uint64_t>(w * 7 + h + 1), 6);
    CensusDeviceKernel kernel(testing::vulkan());
    int bands = 0;
    EXPECT_EQ(kernel.cost_volume(left, right, w, h, window, d_min, D, &bands), reference(left, right, w, h, window, d_min, D));
    EXPECT_EQ(bands, 1);
  }
}

TEST_F(CensusDevice, BandsOfRowsMakeTheSameVolume) {
  // Bands start on the binding offset alignment: with 299-byte rows, every `step` rows.
  const std::uint64_t alignment = std::max<std::uint64_t>(4, testing::vulkan().info().binding_offset_alignment());
  const int step = static_cast<int>(alignment / std::gcd<std::uint64_t>(299, alignment));
  const int w = 23, h = 2 * step + 5, D = 13;
  const auto left = random_grey(w, h, 3, 255), right = random_grey(w, h, 4, 255);
  const std::vector<std::uint8_t> expected = reference(left, right, w, h, {}, -1, D);
  CensusDeviceKernel kernel(testing::vulkan(), static_cast<std::uint64_t>(step) * 299 + alignment);
  int bands = 0;
  EXPECT_EQ(kernel.cost_volume(left, right, w, h, {}, -1, D, &bands), expected);
  EXPECT_EQ(bands, 3);
  EXPECT_THROW(CensusDeviceKernel(testing::vulkan(), 299).cost_volume(left, right, w, h, {}, -1, D), std::runtime_error);
}

TEST_F(CensusDevice, RefusesWhatTheReferenceRefuses) {
  CensusDeviceKernel kernel(testing::vulkan());
  const auto grey = random_grey(4, 4, 1, 255);
  EXPECT_THROW(kernel.cost_volume(grey, grey, 4, 4, {4, 3}, 0, 2), std::invalid_argument);
  EXPECT_THROW(kernel.cost_volume(grey, grey, 4, 4, {11, 7}, 0, 2), std::invalid_argument);
  EXPECT_THROW(kernel.cost_volume(grey, grey, 4, 3, {}, 0, 2), std::invalid_argument);
  EXPECT_THROW(kernel.cost_volume(grey, grey, 4, 4, {}, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
