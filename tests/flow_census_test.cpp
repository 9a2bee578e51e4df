#include "host/flow/flow_census.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/volume_decisions.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "stack_fixtures.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace matchboost {
namespace {

TEST(FlowCensus, HorizontalCandidatesCostWhatStereoCensusCosts) {
  // A flow candidate (-d, 0) is stereo's disparity d: the same Hamming distances, NaN
  // where stereo's volume says outside.
  const cv::Mat first = testing::textured_image(40, 24, 5), second = testing::textured_image(40, 24, 6);
  const int d_min = -3, disparities = 7;
  std::vector<CandidateOffset> candidates;
  for (int k = 0; k < disparities; ++k) candidates.push_back({-(d_min + k), 0});
  const std::vector<float> flow = flow_census_cost(first, second, candidates);
  const std::vector<std::uint8_t> stereo = census_cost_bytes(first, second, d_min, disparities);
  ASSERT_EQ(flow.size(), stereo.size());
  for (std::size_t i = 0; i < flow.size(); ++i) {
    if (stereo[i] == kCensusOutside)
      EXPECT_TRUE(std::isnan(flow[i])) << i;
    else
      EXPECT_EQ(flow[i], static_cast<float>(stereo[i])) << i;
  }
}

TEST(FlowCensus, ATranslatedFrameCostsNothingAtItsMotion) {
  const cv::Mat first = testing::textured_image(48, 32, 9);
  cv::Mat second;
  const cv::Matx23d shift(1, 0, 3, 0, 1, -2);  // second(x + (3, -2)) = first(x)
  cv::warpAffine(first, second, shift, first.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  const std::vector<CandidateOffset> candidates = flow_candidates(4, 1);
  const std::vector<float> cost = flow_census_cost(first, second, candidates);
  std::size_t motion = 0;
  while (candidates[motion].dx != 3 || candidates[motion].dy != -2) ++motion;
  // Away from the borders (census window 9 x 7, clamped), every pixel's own motion has
  // Hamming distance 0, and for nearly all it is the only candidate that has.
  int pixels = 0, unique = 0;
  for (int y = 6; y < 32 - 6; ++y)
    for (int x = 8; x < 48 - 8; ++x) {
      const float* c = &cost[(static_cast<std::size_t>(y) * 48 + static_cast<std::size_t>(x)) * candidates.size()];
      EXPECT_EQ(c[motion], 0.0f) << x << "," << y;
      int zeros = 0;
      for (std::size_t k = 0; k < candidates.size(); ++k) zeros += c[k] == 0.0f;
      ++pixels;
      unique += zeros == 1;
    }
  EXPECT_GT(unique, pixels * 9 / 10);
  const cv::Mat flow = flow_winner_take_all(cost, 48, 32, candidates);
  // Winner-take-all with the parabola's sub-step offset, which stays within half a step.
  EXPECT_NEAR(flow.at<cv::Vec2f>(16, 24)[0], 3.0f, 0.5f);
  EXPECT_NEAR(flow.at<cv::Vec2f>(16, 24)[1], -2.0f, 0.5f);
}

TEST(FlowCensus, FusionMixesTheNormalisedCostsInTheLearnedCostsUnits) {
  const cv::Mat first = testing::textured_image(20, 12, 2), second = testing::textured_image(20, 12, 3);
  const std::vector<CandidateOffset> candidates = flow_candidates(2, 1);
  std::vector<float> learned(first.total() * candidates.size());
  for (std::size_t i = 0; i < learned.size(); ++i) learned[i] = static_cast<float>((i * 37) % 101) - 50.0f;
  learned[5] = std::nanf("");
  const std::vector<float> census = flow_census_cost(first, second, candidates);
  const CostScale units = cost_scale(learned);
  const std::vector<float> a = normalise_cost(learned), b = normalise_cost(census);
  for (const float share : {0.0f, 0.3f, 1.0f}) {
    const std::vector<float> fused = fuse_flow_census(learned, first, second, candidates, {share, {}});
    ASSERT_EQ(fused.size(), learned.size());
    for (std::size_t i = 0; i < fused.size(); ++i) {
      if (std::isnan(a[i]) || std::isnan(b[i])) {
        EXPECT_TRUE(std::isnan(fused[i])) << i;
        continue;
      }
      EXPECT_FLOAT_EQ(fused[i], (share * a[i] + (1.0f - share) * b[i]) * units.spread) << i;
    }
  }
  EXPECT_THROW(fuse_flow_census(learned, first, second, candidates, {1.5f, {}}), std::invalid_argument);
  EXPECT_THROW(fuse_flow_census(std::vector<float>(3), first, second, candidates, {0.5f, {}}), std::invalid_argument);
  EXPECT_THROW(flow_census_cost(first, second(cv::Rect(0, 0, 19, 12)).clone(), candidates), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
