// The fine channels of the average features: census bits and raw Lab against their
// definitions, their names and textual form, and the stack that appends them after the
// texton responses, on the device and the CPU alike.

#include "host/features/fine_channels.hpp"
#include "host/features/texton.hpp"
#include "host/stack/representation_stack.hpp"
#include "kernels_ref/census.hpp"
#include "stack_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace matchboost::features {
namespace {

TEST(FineChannels, CensusBitsAndLabFollowTheirDefinitions) {
  const cv::Mat image = testing::textured_image(23, 17, 3);
  const FineChannelParams params{true, 5, 3};
  const DescriptorImage fine = fine_channels(image, params);
  ASSERT_EQ(fine.dims, 3 + 14);
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const cv::Mat lab = cielab(image);
  const auto at = [&](int x, int y) { return grey.at<std::uint8_t>(std::clamp(y, 0, 16), std::clamp(x, 0, 22)); };
  int set = 0;
  for (int y = 0; y < 17; ++y)
    for (int x = 0; x < 23; ++x) {
      const float* f = fine.at(x, y);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(f[c], lab.at<cv::Vec3f>(y, x)[c]);
      int bit = 3;
      // Row-major window order, the centre left out, borders replicated.
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const float expected = at(x + dx, y + dy) < at(x, y) ? 1.0f : 0.0f;
          EXPECT_EQ(f[bit], expected) << x << "," << y << " bit " << bit - 3;
          set += f[bit] == 1.0f;
          ++bit;
        }
    }
  EXPECT_GT(set, 17 * 23 * 14 / 4);  // a textured image sets many bits, not a constant's none
  EXPECT_EQ(fine_channel_names(params).size(), 17u);
  EXPECT_EQ(fine_channel_names(params)[3], "census(-2,-1)");
  EXPECT_EQ(fine_channel_names(params).back(), "census(2,1)");
  EXPECT_EQ(fine_channels(image, {}).dims, 0);
}

TEST(FineChannels, TextRoundTripsAndBadSetsAreRejected) {
  for (const char* text : {"none", "lab", "census5x5", "lab+census9x7", "census1x3"})
    EXPECT_EQ(fine_channels_text(parse_fine_channels(text)), text);
  EXPECT_EQ(parse_fine_channels("lab+census5x5"), (FineChannelParams{true, 5, 5}));
  for (const char* bad : {"", "lab+", "census", "census4x5", "census5", "census5x5x", "labcensus5x5", "census9x9", "census-1x3"})
    EXPECT_THROW(parse_fine_channels(bad), std::invalid_argument) << bad;
  EXPECT_THROW(fine_channels(testing::textured_image(8, 8, 1), {false, 3, 4}), std::invalid_argument);
  EXPECT_THROW(fine_channels(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), {true, 3, 3}), std::invalid_argument);
}

class FineChannelStack : public testing::VulkanTest {};

// The average features hold the 17 texton responses, then the fine channels in fixed
// point (a census bit is exactly the fixed-point scale); their integral images are the
// same bit for bit on the device and the CPU, over several device buffers too.
TEST_F(FineChannelStack, AppendsTheFineChannelsExactlyOnEveryPath) {
  const cv::Mat image = testing::textured_image(41, 29, 5);
  StackConfig config = testing::sampled_config(image, 8);
  config.fine = {true, 3, 3};
  StackIntermediates mid;
  const RepresentationStack cpu(image, config, StackPath::cpu_reference, nullptr, nullptr, 0, &mid);
  ASSERT_EQ(cpu.shape(Representation::texton_mean).channels, 17 + 3 + 8);
  const DescriptorImage fine = fine_channels(image, config.fine);
  const DescriptorImage texton = texton_responses(image, config.descriptors.texton);
  const std::int32_t scale = cpu.texton_scale();
  for (std::size_t p = 0; p < fine.pixels(); ++p) {
    EXPECT_EQ(mid.average_values.plane(16)[p], std::lround(texton.data[p * 17 + 16] * static_cast<float>(scale)));
    for (int c = 0; c < fine.dims; ++c)
      EXPECT_EQ(mid.average_values.plane(17 + c)[p],
                std::lround(fine.data[p * static_cast<std::size_t>(fine.dims) + static_cast<std::size_t>(c)] *
                            static_cast<float>(scale)));
  }
  const std::vector<std::uint32_t> expected = cpu.integral(Representation::texton_mean).sums;
  const RepresentationStack gpu(image, config, StackPath::device, &testing::vulkan());
  EXPECT_EQ(gpu.integral(Representation::texton_mean).sums, expected);
  const std::uint64_t plane_bytes = (41 + 1) * (29 + 1) * 4;
  const RepresentationStack split(image, config, StackPath::device, &testing::vulkan(), nullptr, 5 * plane_bytes);
  EXPECT_GT(split.chunk_count(Representation::texton_mean), 4);
  EXPECT_EQ(split.integral(Representation::texton_mean).sums, expected);
}

}  // namespace
}  // namespace matchboost::features
