// SGM over flow's candidate grid (host/flow/flow_sgm.hpp): the documented chain of the
// reference kernels bit for bit, NaN kept where the vector leaves the frame, and what SGM
// is for: a constant flow recovered where the winner-take-all of a noisy cost fails.
#include "host/flow/flow_sgm.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/volume_decisions.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace matchboost {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat random_frame(testing::Random& random, int width, int height) {
  cv::Mat frame(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      frame.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(random.uniform(0, 255)),
                                            static_cast<std::uint8_t>(random.uniform(0, 255)),
                                            static_cast<std::uint8_t>(random.uniform(0, 255)));
  return frame;
}

TEST(FlowSgm, IsTheReferenceAggregationOfTheCostsBytesWithNanKept) {
  testing::Random random(41);
  const int width = 11, height = 7;
  const std::vector<CandidateOffset> candidates = flow_candidates(2, 1);
  const cv::Mat frame = random_frame(random, width, height);
  std::vector<float> cost(static_cast<std::size_t>(width * height) * candidates.size());
  for (float& c : cost) c = random.uniform(0, 9) == 0 ? kNaN : static_cast<float>(random.uniform(-500, 500)) / 100.0f;
  const FlowSgmParams params{{7, 90}};
  const std::vector<float> aggregated = flow_sgm_cost(cost, frame, candidates, params);

  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  const SgmSums expected = sgm_aggregate_grid(sgm_cost_bytes(normalise_cost(cost)), {grey.ptr<std::uint8_t>(), grey.total()},
                                              width, height, {5, 5}, params.penalties);
  ASSERT_EQ(aggregated.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (std::isnan(cost[i]))
      EXPECT_TRUE(std::isnan(aggregated[i])) << i;
    else
      EXPECT_EQ(aggregated[i], static_cast<float>(expected[i])) << i;
  }
}

// Every pixel moves by (1, -1); its cost is lowest there, except at a third of the pixels,
// where a random other vector is lower still (an outlier the winner-take-all takes).
TEST(FlowSgm, RecoversAConstantFlowThatTheWinnerTakeAllLosesToOutliers) {
  testing::Random random(43);
  const int width = 24, height = 18;
  const std::vector<CandidateOffset> candidates = flow_candidates(3, 1);
  const std::size_t n = candidates.size();
  std::size_t truth = 0;
  while (candidates[truth].dx != 1 || candidates[truth].dy != -1) ++truth;
  cv::Mat frame(height, width, CV_8UC3, cv::Scalar(90, 100, 110));  // flat: P2 is not lowered anywhere
  std::vector<float> cost(static_cast<std::size_t>(width * height) * n);
  for (std::size_t p = 0; p < static_cast<std::size_t>(width * height); ++p) {
    for (std::size_t k = 0; k < n; ++k) cost[p * n + k] = 1.0f + static_cast<float>(random.uniform(0, 100)) / 100.0f;
    cost[p * n + truth] = 0.5f;
    if (random.uniform(0, 2) == 0) cost[p * n + static_cast<std::size_t>(random.uniform(0, static_cast<std::int64_t>(n) - 1))] = 0.0f;
  }
  const auto wrong = [&](std::span<const float> volume) {
    const cv::Mat flow = flow_winner_take_all(volume, width, height, candidates);
    int count = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
        count += std::hypot(f[0] - 1.0f, f[1] + 1.0f) > 0.5f;
      }
    return count;
  };
  const int pixels = width * height;
  EXPECT_GT(wrong(cost), pixels / 5);
  EXPECT_LT(wrong(flow_sgm_cost(cost, frame, candidates, FlowSgmParams{})), pixels / 50);
}

TEST(FlowSgm, RefusesCandidatesThatAreNoGridAndVolumesOfAnotherSize) {
  testing::Random random(47);
  const cv::Mat frame = random_frame(random, 4, 3);
  const std::vector<CandidateOffset> grid = flow_candidates(1, 1);
  EXPECT_THROW(flow_sgm_cost(std::vector<float>(12 * 9), frame, std::vector<CandidateOffset>{{0, 0}, {1, 0}}, {}),
               std::invalid_argument);
  EXPECT_THROW(flow_sgm_cost(std::vector<float>(12 * 9 - 1), frame, grid, {}), std::invalid_argument);
  EXPECT_NO_THROW(flow_sgm_cost(std::vector<float>(12 * 9), frame, grid, {}));
}

}  // namespace
}  // namespace matchboost
