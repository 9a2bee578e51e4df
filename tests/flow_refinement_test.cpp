#include "host/flow/flow_refinement.hpp"
#include "stack_fixtures.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace matchboost {
namespace {

// The mean end-point error against a constant flow, `margin` px in from the border
// (where the second frame has no content for the first's pixels).
double mean_error(const cv::Mat& flow, cv::Vec2f truth, int margin) {
  double total = 0.0;
  int n = 0;
  for (int y = margin; y < flow.rows - margin; ++y)
    for (int x = margin; x < flow.cols - margin; ++x) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      total += std::hypot(f[0] - truth[0], f[1] - truth[1]);
      ++n;
    }
  return total / n;
}

TEST(FlowRefinement, ResizingScalesTheComponentsWithTheSize) {
  const cv::Mat flow(4, 6, CV_32FC2, cv::Scalar(1.5, -2.0));
  const cv::Mat larger = resize_flow(flow, {12, 16});
  ASSERT_EQ(larger.size(), cv::Size(12, 16));
  EXPECT_FLOAT_EQ(larger.at<cv::Vec2f>(5, 7)[0], 3.0f);
  EXPECT_FLOAT_EQ(larger.at<cv::Vec2f>(5, 7)[1], -8.0f);
}

TEST(FlowRefinement, HolesTakeTheFlowOfTheirOwnColour) {
  // Left half dark moving right, right half bright moving up-left; a hole on the bright
  // side next to the edge, where the dark side is as near as the bright one.
  cv::Mat image(10, 10, CV_8UC3, cv::Scalar(20, 20, 20)), flow(10, 10, CV_32FC2, cv::Scalar(1, 0));
  image(cv::Rect(5, 0, 5, 10)).setTo(cv::Scalar(230, 230, 230));
  flow(cv::Rect(5, 0, 5, 10)).setTo(cv::Scalar(-3, 2));
  cv::Mat valid(10, 10, CV_8UC1, cv::Scalar(255));
  valid.at<std::uint8_t>(4, 5) = 0;
  flow.at<cv::Vec2f>(4, 5) = {100.0f, 100.0f};  // what the hole held: replaced
  const cv::Mat filled = fill_invalid_flow(flow, valid, image);
  EXPECT_NEAR(filled.at<cv::Vec2f>(4, 5)[0], -3.0f, 1e-3);
  EXPECT_NEAR(filled.at<cv::Vec2f>(4, 5)[1], 2.0f, 1e-3);
  EXPECT_EQ(filled.at<cv::Vec2f>(3, 5), flow.at<cv::Vec2f>(3, 5));  // valid pixels stay

  // A hole farther than the first window from any valid pixel still gets filled.
  cv::Mat sparse(10, 10, CV_8UC1, cv::Scalar(0));
  sparse.at<std::uint8_t>(0, 0) = 255;
  const cv::Mat from_one = fill_invalid_flow(flow, sparse, image);
  EXPECT_EQ(from_one.at<cv::Vec2f>(9, 9), flow.at<cv::Vec2f>(0, 0));

  // Nothing valid: nothing to fill from.
  const cv::Mat none = fill_invalid_flow(flow, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), image);
  EXPECT_EQ(cv::norm(none, flow, cv::NORM_INF), 0.0);
}

TEST(FlowRefinement, ACoarseFlowIsRefinedToTheFramesSizeAndCloserToTheTruth) {
  // The second frame is the first moved by a sub-pixel translation; the coarse flow is
  // at quarter size and 0.2 quarter-size pixels (0.8 px at full size) off.
  const cv::Mat first = testing::textured_image(160, 120, 11);
  const cv::Vec2f truth(2.5f, -1.25f);
  cv::Mat second;
  const cv::Matx23d shift(1, 0, truth[0], 0, 1, truth[1]);
  cv::warpAffine(first, second, shift, first.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  // second(x + truth) = first(x): the flow of frame t is +truth.
  const cv::Mat coarse(30, 40, CV_32FC2, cv::Scalar(truth[0] / 4 + 0.2, truth[1] / 4 - 0.1));
  cv::Mat valid(coarse.size(), CV_8UC1, cv::Scalar(255));
  valid(cv::Rect(10, 10, 5, 5)).setTo(0);

  const cv::Mat refined = refine_flow(coarse, valid, first, second);
  ASSERT_EQ(refined.size(), first.size());
  ASSERT_EQ(refined.type(), CV_32FC2);
  const double before = mean_error(resize_flow(coarse, first.size()), truth, 12);
  const double after = mean_error(refined, truth, 12);
  EXPECT_NEAR(before, std::hypot(0.8, 0.4), 1e-3);
  EXPECT_LT(after, 0.2) << "the upsampled coarse flow was " << before << " px off";
}

TEST(FlowRefinement, BadInputIsRefused) {
  const cv::Mat frame = testing::textured_image(16, 12, 3);
  const cv::Mat coarse(6, 8, CV_32FC2, cv::Scalar(0, 0));
  EXPECT_THROW(refine_flow(coarse, {}, frame, frame(cv::Rect(0, 0, 15, 12)).clone()), std::invalid_argument);
  EXPECT_THROW(refine_flow(cv::Mat(24, 32, CV_32FC2, cv::Scalar(0, 0)), {}, frame, frame), std::invalid_argument);
  EXPECT_THROW(refine_flow(coarse, cv::Mat(5, 8, CV_8UC1, cv::Scalar(0)), frame, frame), std::invalid_argument);
  EXPECT_THROW(refine_flow(cv::Mat(6, 8, CV_32FC1, cv::Scalar(0)), {}, frame, frame), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
