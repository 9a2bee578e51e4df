// Box sums: the shared helper (reference and shader) against brute-force summation.

#include "host/stack/box_sums.hpp"
#include "host/vk/check.hpp"
#include "kernels_ref/box_sums.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace matchboost {
namespace {

using testing::random_planes;
using testing::vulkan;

// Brute force: sum the raw pixels of channel c over the clipped box, in int64.
std::int64_t brute_force_sum(const ChannelPlanes& in, int cell, const BoxQuery& q, std::int64_t* area) {
  const int gw = (in.width + cell - 1) / cell, gh = (in.height + cell - 1) / cell;
  std::int64_t sum = 0;
  *area = 0;
  for (int gy = q.py + q.rect.y0; gy < q.py + q.rect.y1; ++gy)
    for (int gx = q.px + q.rect.x0; gx < q.px + q.rect.x1; ++gx) {
      if (gx < 0 || gy < 0 || gx >= gw || gy >= gh) continue;
      ++*area;
      for (int y = gy * cell; y < std::min((gy + 1) * cell, in.height); ++y)
        for (int x = gx * cell; x < std::min((gx + 1) * cell, in.width); ++x)
          sum += in.plane(static_cast<int>(q.channel))[static_cast<std::size_t>(y * in.width + x)];
    }
  return sum;
}

// Every grid position, with rectangles that hang over each edge, cover the whole grid,
// lie entirely outside it, or are empty.
std::vector<BoxQuery> edge_queries(int grid_width, int grid_height, int channels) {
  const int offsets[] = {-9, -3, -1, 0, 1, 2, 8};
  std::vector<BoxQuery> queries;
  std::uint32_t channel = 0;
  for (int py = 0; py < grid_height; ++py)
    for (int px = 0; px < grid_width; ++px)
      for (int x0 : offsets)
        for (int x1 : offsets)
          for (int y0 : offsets)
            for (int y1 : offsets) {
              if (x1 < x0 || y1 < y0) continue;
              queries.push_back({px, py, {x0, y0, x1, y1}, channel});
              channel = (channel + 1) % static_cast<std::uint32_t>(channels);
            }
  return queries;
}

class BoxSums : public testing::VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(BoxSums, ReferenceAndDeviceEqualBruteForceOverEveryEdge) {
  const int cell = GetParam();
  const ChannelPlanes in = random_planes(7 * cell - 1, 5 * cell - 2, 3, -100000, 100000, 42u);
  const IntegralPlanes integral = integral_image_ref(in, cell);
  const std::vector<BoxQuery> queries = edge_queries(integral.shape.grid_width(), integral.shape.grid_height(), 3);
  const std::vector<BoxSumResult> ref = box_sums_ref(integral, queries);
  BoxSumKernel kernel(vulkan());
  const std::vector<BoxSumResult> gpu = kernel.run(integral, queries);
  ASSERT_EQ(ref.size(), queries.size());
  ASSERT_EQ(gpu.size(), queries.size());
  int empty = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    std::int64_t area = 0;
    const std::int64_t expected = brute_force_sum(in, cell, queries[i], &area);
    ASSERT_EQ(ref[i].sum, expected) << "query " << i;
    ASSERT_EQ(ref[i].area, area) << "query " << i;
    ASSERT_EQ(gpu[i], ref[i]) << "query " << i;
    empty += area == 0;
  }
  EXPECT_GT(empty, 0);  // the set does include boxes clipped to nothing
}

INSTANTIATE_TEST_SUITE_P(Cells, BoxSums, ::testing::Values(1, 4));

// Values near 2^28 make the integral image itself overflow int32 and wrap around
// uint32 many times; every box whose true sum fits int32 must still come out exact.
TEST_F(BoxSums, ExactThroughWraparound) {
  const int width = 24, height = 16;
  ChannelPlanes in(width, height, 1);
  testing::Random random(3);
  for (std::int32_t& v : in.values) {
    const auto magnitude = static_cast<std::int32_t>((1 << 28) + random.uniform(0, 1000));
    v = random.uniform(0, 3) == 0 ? -magnitude : magnitude;
  }
  const IntegralPlanes integral = integral_image_ref(in, 1);
  std::int64_t total = 0;
  for (std::int32_t v : in.values) total += v;
  ASSERT_GT(total, std::int64_t{std::numeric_limits<std::uint32_t>::max()});  // the full-image sum wraps

  std::vector<BoxQuery> queries;
  std::vector<std::int64_t> expected;
  for (int py = 0; py < height; ++py)
    for (int px = 0; px < width; ++px)
      for (int w = 1; w <= 4; ++w)
        for (int h = 1; h <= 3; ++h) {
          const BoxQuery q{px, py, {0, 0, w, h}, 0};
          std::int64_t area = 0;
          const std::int64_t sum = brute_force_sum(in, 1, q, &area);
          if (sum < std::numeric_limits<std::int32_t>::min() || sum > std::numeric_limits<std::int32_t>::max()) continue;
          queries.push_back(q);
          expected.push_back(sum);
        }
  ASSERT_GT(queries.size(), 1000u);
  const std::vector<BoxSumResult> ref = box_sums_ref(integral, queries);
  BoxSumKernel kernel(vulkan());
  const std::vector<BoxSumResult> gpu = kernel.run(integral, queries);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(ref[i].sum, expected[i]) << "query " << i;
    ASSERT_EQ(gpu[i], ref[i]) << "query " << i;
  }
}

// Planes streamed in chunks: queries on every channel land in the right chunk.
TEST_F(BoxSums, QueriesAcrossChannelChunks) {
  const ChannelPlanes in = random_planes(20, 10, 9, -500, 500, 8u);
  const IntegralPlanes integral = integral_image_ref(in, 1);
  const std::vector<BoxQuery> queries = edge_queries(20, 10, 9);
  BoxSumKernel kernel(vulkan(), /*binding_limit=*/integral.shape.plane_size() * 4 * 2);  // two planes per chunk
  EXPECT_EQ(kernel.run(integral, queries), box_sums_ref(integral, queries));
}

TEST_F(BoxSums, QueryOnMissingChannelIsAnError) {
  const IntegralPlanes integral = integral_image_ref(random_planes(4, 4, 2, 0, 9, 1u), 1);
  const std::vector<BoxQuery> queries{{0, 0, {0, 0, 1, 1}, 2}};
  EXPECT_THROW(box_sums_ref(integral, queries), std::out_of_range);
  BoxSumKernel kernel(vulkan());
  EXPECT_THROW(kernel.run(integral, queries), std::out_of_range);
}

// The harness itself: a deliberate misuse must reach the validation messenger, or the
// "no validation message" checks of every other test would prove nothing.
TEST(ValidationLayer, ReportsMisuse) {
  vk::Context& context = vulkan();
  context.take_validation_messages();
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 0;  // invalid: VUID-VkBufferCreateInfo-size-00912
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult result = vkCreateBuffer(context.device(), &info, nullptr, &buffer);
  if (result == VK_SUCCESS && buffer != VK_NULL_HANDLE) vkDestroyBuffer(context.device(), buffer, nullptr);
  EXPECT_FALSE(context.take_validation_messages().empty());
}

}  // namespace
}  // namespace matchboost
