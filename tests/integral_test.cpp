// Integral images: the Vulkan kernels against the reference, bit for bit.

#include "host/stack/integral.hpp"
#include "kernels_ref/integral.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <ostream>

namespace matchboost {
namespace {

using testing::random_planes;
using testing::vulkan;

struct Case {
  int width, height, channels, cell;
};
std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << c.width << "x" << c.height << "x" << c.channels << " cell " << c.cell;
}

// Index of the first differing element, or -1.
long long first_difference(const IntegralPlanes& a, const IntegralPlanes& b) {
  if (a.sums.size() != b.sums.size()) return 0;
  for (std::size_t i = 0; i < a.sums.size(); ++i)
    if (a.sums[i] != b.sums[i]) return static_cast<long long>(i);
  return -1;
}

class IntegralEquivalence : public testing::VulkanTest, public ::testing::WithParamInterface<Case> {};

// Values over the whole int32 range: the integral images wrap around constantly, and
// the device must wrap exactly as the reference does.
TEST_P(IntegralEquivalence, DeviceMatchesReferenceBitForBit) {
  const Case c = GetParam();
  const ChannelPlanes input = random_planes(c.width, c.height, c.channels, std::numeric_limits<std::int32_t>::min(),
                                            std::numeric_limits<std::int32_t>::max(), 1234u + static_cast<unsigned>(c.width));
  const IntegralPlanes expected = integral_image_ref(input, c.cell);
  IntegralImageKernel kernel(vulkan());
  const IntegralPlanes actual = kernel.run(input, c.cell);
  EXPECT_EQ(actual.shape.grid_width(), expected.shape.grid_width());
  EXPECT_EQ(actual.shape.grid_height(), expected.shape.grid_height());
  EXPECT_EQ(first_difference(actual, expected), -1);
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, IntegralEquivalence,
    ::testing::Values(Case{1, 1, 1, 1}, Case{1, 1, 3, 1}, Case{1, 97, 2, 1}, Case{97, 1, 2, 1}, Case{37, 23, 5, 1},
                      Case{512, 3, 2, 1}, Case{513, 3, 2, 1}, Case{1025, 2, 1, 1}, Case{1241, 376, 17, 1},
                      // k x k grids, including sizes that leave partial cells at the right and bottom
                      Case{1, 1, 2, 4}, Case{3, 2, 2, 4}, Case{1, 97, 2, 4}, Case{97, 1, 2, 4}, Case{37, 23, 5, 4},
                      Case{38, 22, 3, 3}, Case{64, 64, 2, 8}, Case{1241, 376, 8, 4}));

TEST(IntegralReference, MatchesHandComputedSums) {
  // 3 x 2 image, one channel: rows (1 2 3) and (4 5 6).
  ChannelPlanes in(3, 2, 1);
  in.values = {1, 2, 3, 4, 5, 6};
  const IntegralPlanes full = integral_image_ref(in, 1);
  EXPECT_EQ(full.sums, (std::vector<std::uint32_t>{0, 0, 0, 0, 0, 1, 3, 6, 0, 5, 12, 21}));
  // 2 x 2 cells: cell (0,0) = 1+2+4+5 = 12, cell (1,0) = 3+6 = 9.
  const IntegralPlanes grid = integral_image_ref(in, 2);
  EXPECT_EQ(grid.sums, (std::vector<std::uint32_t>{0, 0, 0, 0, 12, 21}));
}

// More than 2048 channels on the 4 x 4 grid of a KITTI-size image: the integral planes
// alone (> 128 MiB) exceed one storage binding on lavapipe, so the split path runs.
TEST_F(IntegralEquivalence, ManyGridChannelsAreSplitAcrossBindings) {
  const int width = 1241, height = 376, channels = 2048, cell = 4;
  // Soft-assignment-like weights (0..255): the production value range for bags of words.
  const ChannelPlanes input = random_planes(width, height, channels, 0, 255, 99u);
  const IntegralPlanes expected = integral_image_ref(input, cell);
  ASSERT_GT(expected.sums.size() * sizeof(std::uint32_t), std::size_t{128} << 20);
  IntegralImageKernel kernel(vulkan());
  IntegralRunStats stats;
  const IntegralPlanes actual = kernel.run(input, cell, &stats);
  EXPECT_GT(stats.chunks, 1);
  EXPECT_EQ(first_difference(actual, expected), -1);
}

// A lowered binding limit forces many small chunks, including a short last chunk.
TEST_F(IntegralEquivalence, ChunkBoundariesAreSeamless) {
  const ChannelPlanes input = random_planes(33, 17, 23, -1000, 1000, 5u);
  const IntegralPlanes expected = integral_image_ref(input, 1);
  // The output planes (34 x 18 with the border) are the wider binding: 5 per chunk.
  IntegralImageKernel kernel(vulkan(), /*binding_limit=*/expected.shape.plane_size() * sizeof(std::uint32_t) * 5);
  IntegralRunStats stats;
  const IntegralPlanes actual = kernel.run(input, 1, &stats);
  EXPECT_EQ(stats.chunks, 5);
  EXPECT_EQ(first_difference(actual, expected), -1);
}

TEST_F(IntegralEquivalence, ReusedKernelHandlesChangingShapes) {
  IntegralImageKernel kernel(vulkan());
  for (const Case c : {Case{50, 40, 6, 4}, Case{7, 9, 2, 1}, Case{120, 3, 1, 2}}) {
    const ChannelPlanes input = random_planes(c.width, c.height, c.channels, -50, 50, 7u);
    EXPECT_EQ(first_difference(kernel.run(input, c.cell), integral_image_ref(input, c.cell)), -1) << c;
  }
}

// llvmpipe silently ends loops after 65535 iterations per invocation; a column that
// long must be refused there, not summed wrongly. Elsewhere it must be right.
TEST_F(IntegralEquivalence, LoopBudgetIsRespected) {
  const ChannelPlanes input = random_planes(2, 40000, 1, -9, 9, 17u);
  IntegralImageKernel kernel(vulkan());
  if (vulkan().info().max_shader_loop_iterations != 0 && vulkan().info().max_shader_loop_iterations < 40000 * 3) {
    EXPECT_THROW(kernel.run(input, 1), std::runtime_error);
  } else {
    EXPECT_EQ(first_difference(kernel.run(input, 1), integral_image_ref(input, 1)), -1);
  }
}

TEST_F(IntegralEquivalence, BadInputIsRejectedOnBothPaths) {
  IntegralImageKernel kernel(vulkan());
  const ChannelPlanes empty(0, 5, 1);
  EXPECT_THROW(integral_image_ref(empty, 1), std::invalid_argument);
  EXPECT_THROW(kernel.run(empty, 1), std::invalid_argument);
  const ChannelPlanes ok(4, 4, 1);
  EXPECT_THROW(integral_image_ref(ok, 0), std::invalid_argument);
  EXPECT_THROW(kernel.run(ok, 0), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
