#include "host/flow/flow_proposals.hpp"
#include "stack_fixtures.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace matchboost {
namespace {

class FlowProposals : public ::testing::Test {
 protected:
  void SetUp() override {
    first_ = testing::textured_image(96, 64, 21);
    const cv::Matx23d shift(1, 0, kTruth[0], 0, 1, kTruth[1]);  // second(x + truth) = first(x)
    cv::warpAffine(first_, second_, shift, first_.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  }

  const cv::Vec2f kTruth{3.0f, -2.0f};
  static constexpr int kMargin = 12;  // beyond the border, where the second frame has no content
  cv::Mat first_, second_;
};

TEST_F(FlowProposals, TheTrueFlowWarpsWithoutErrorAndAWrongOneDoesNot) {
  const cv::Mat truth(first_.size(), CV_32FC2, cv::Scalar(kTruth[0], kTruth[1]));
  const cv::Mat zero(first_.size(), CV_32FC2, cv::Scalar(0, 0));
  const cv::Mat right = windowed_warp_error(first_, second_, truth), wrong = windowed_warp_error(first_, second_, zero);
  ASSERT_EQ(right.type(), CV_32FC1);
  const cv::Rect inside(kMargin, kMargin, first_.cols - 2 * kMargin, first_.rows - 2 * kMargin);
  double largest_right = 0.0, least_wrong = 0.0;
  cv::minMaxLoc(right(inside), nullptr, &largest_right);
  cv::minMaxLoc(wrong(inside), &least_wrong);
  EXPECT_LT(largest_right, 1e-3);
  EXPECT_GT(least_wrong, 1.0);
}

TEST_F(FlowProposals, EachPixelKeepsTheProposalThatIsRightThere) {
  // Each proposal holds the true motion on one half of the frame and none on the other.
  const int half = first_.cols / 2;
  cv::Mat left_right(first_.size(), CV_32FC2, cv::Scalar(0, 0)), right_right = left_right.clone();
  left_right(cv::Rect(0, 0, half, first_.rows)).setTo(cv::Scalar(kTruth[0], kTruth[1]));
  right_right(cv::Rect(half, 0, first_.cols - half, first_.rows)).setTo(cv::Scalar(kTruth[0], kTruth[1]));
  const cv::Mat proposals[] = {left_right, right_right};
  const FusedFlow fused = fuse_flow_proposals(first_, second_, proposals);
  ASSERT_EQ(fused.flow.size(), first_.size());
  ASSERT_EQ(fused.choice.type(), CV_8UC1);
  // Away from the seam (window and median) and the border: the right proposal, and the
  // refined flow on the truth.
  const int reach = FlowProposalFusion{}.window_radius + FlowProposalFusion{}.median;
  for (int y = kMargin; y < first_.rows - kMargin; ++y)
    for (int x = kMargin; x < first_.cols - kMargin; ++x) {
      if (std::abs(x - half) <= reach) continue;
      ASSERT_EQ(fused.choice.at<std::uint8_t>(y, x), x < half ? 0 : 1) << x << "," << y;
      const cv::Vec2f f = fused.flow.at<cv::Vec2f>(y, x);
      EXPECT_LT(std::hypot(f[0] - kTruth[0], f[1] - kTruth[1]), 0.25) << x << "," << y;
    }
}

TEST_F(FlowProposals, BadInputIsRefused) {
  const cv::Mat flow(first_.size(), CV_32FC2, cv::Scalar(0, 0));
  const cv::Mat one[] = {flow};
  EXPECT_THROW(fuse_flow_proposals(first_, second_(cv::Rect(0, 0, 95, 64)).clone(), one), std::invalid_argument);
  EXPECT_THROW(fuse_flow_proposals(first_, second_, std::span<const cv::Mat>{}), std::invalid_argument);
  const cv::Mat smaller[] = {cv::Mat(32, 48, CV_32FC2, cv::Scalar(0, 0))};
  EXPECT_THROW(fuse_flow_proposals(first_, second_, smaller), std::invalid_argument);
  FlowProposalFusion even;
  even.median = 4;
  EXPECT_THROW(fuse_flow_proposals(first_, second_, one, even), std::invalid_argument);
  EXPECT_THROW(windowed_warp_error(first_, second_, cv::Mat(first_.size(), CV_32FC1, cv::Scalar(0))), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
