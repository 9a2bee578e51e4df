// SGM's aggregation on the Vulkan device (host/sgm/sgm_device.hpp) against the reference,
// bit for bit: odd shapes, a single row or column, more disparities than columns, one
// disparity, more disparities than lanes, the extreme penalties, and volumes split into
// many bands by a small binding limit, so that path lines carry from band to band.
#include "host/sgm/sgm_device.hpp"
#include "kernels_ref/sgm.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace matchboost {
namespace {

struct Volume {
  int width, height, disparities;
  std::vector<std::uint8_t> cost, grey;
};

Volume random_volume(int w, int h, int D, std::uint64_t seed, int grey_range = 255) {
  testing::Random random(seed);
  const auto pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  Volume v{w, h, D, std::vector<std::uint8_t>(pixels * static_cast<std::size_t>(D)), std::vector<std::uint8_t>(pixels)};
  for (std::uint8_t& c : v.cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
  for (std::uint8_t& g : v.grey) g = static_cast<std::uint8_t>(random.uniform(0, grey_range));
  return v;
}

class SgmDevice : public testing::VulkanTest {};

TEST_F(SgmDevice, EqualsTheReferenceBitForBitOnEveryShape) {
  for (const auto& [w, h, D, p1, p2] : {std::tuple{37, 23, 17, 10, 120}, std::tuple{13, 1, 40, 40, 480},
                                        std::tuple{1, 19, 9, 0, 0}, std::tuple{64, 31, 64, 255, 7936},
                                        std::tuple{6, 9, 20, 7, 90}, std::tuple{11, 7, 1, 5, 50},
                                        std::tuple{29, 17, 70, 12, 200}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(D));
    const Volume v = random_volume(w, h, D, static_cast<std::uint64_t>(w * 1000 + D));
    const SgmParams params{p1, p2};
    const SgmSums reference = sgm_aggregate(v.cost, v.grey, w, h, D, params);
    for (const std::uint32_t lanes : {0u, 5u, 32u}) {
      SgmDeviceKernel kernel(testing::vulkan(), 0, lanes);
      SgmRunStats stats;
      EXPECT_EQ(kernel.aggregate(v.cost, v.grey, w, h, D, params, &stats), reference) << kernel.lanes() << " lanes";
      EXPECT_EQ(stats.bands, 1);
    }
  }
}

TEST_F(SgmDevice, BandsCarryThePathLinesAcrossTheirBorders) {
  // Rows of 23 x 13 x 2 bytes of sums: a limit of a few rows splits the volume into bands
  // of 1 to 4 rows, odd byte offsets included.
  const Volume v = random_volume(23, 19, 13, 5, 60);
  const SgmParams params{9, 150};
  const SgmSums reference = sgm_aggregate(v.cost, v.grey, v.width, v.height, v.disparities, params);
  const vk::DeviceInfo& info = testing::vulkan().info();
  const std::uint64_t alignment = std::max<std::uint64_t>(4, info.binding_offset_alignment());
  for (const std::uint64_t rows : {1u, 2u, 4u}) {
    SCOPED_TRACE(std::to_string(rows) + " rows a band");
    SgmDeviceKernel kernel(testing::vulkan(), rows * 23 * 13 * 2 + 2 * alignment);
    SgmRunStats stats;
    EXPECT_EQ(kernel.aggregate(v.cost, v.grey, v.width, v.height, v.disparities, params, &stats), reference);
    EXPECT_EQ(stats.bands, static_cast<int>((19 + rows - 1) / rows));
  }
}

TEST_F(SgmDevice, RefusesWhatItCannotAggregate) {
  SgmDeviceKernel kernel(testing::vulkan(), 64);
  const Volume v = random_volume(8, 4, 8, 1);
  EXPECT_THROW(kernel.aggregate(v.cost, v.grey, 8, 4, 8, {}), std::runtime_error);  // a row of sums is 128 bytes
  EXPECT_THROW(SgmDeviceKernel(testing::vulkan()).aggregate(v.cost, v.grey, 8, 4, 9, {}), std::invalid_argument);
  EXPECT_THROW(SgmDeviceKernel(testing::vulkan()).aggregate(v.cost, v.grey, 8, 4, 8, {10, 9000}), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
