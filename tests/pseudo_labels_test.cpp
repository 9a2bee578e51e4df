// Pseudo ground truth from census + SGM (host/training/pseudo_labels.hpp): on a shifted
// scene the labels are the shift, the share kept is the share asked for, and the
// confidence measures keep textured pixels before flat and repeated ones.

#include "host/training/pseudo_labels.hpp"
#include "stack_fixtures.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace matchboost::training {
namespace {

constexpr int kWidth = 96, kHeight = 48, kShift = 5, kMaxDisparity = 16;

// The left view of `right` seen kShift px further right: left(x) = right(x - kShift).
cv::Mat shifted_left(const cv::Mat& right) {
  cv::Mat left;
  cv::copyMakeBorder(right(cv::Rect(0, 0, right.cols - kShift, right.rows)), left, 0, 0, kShift, 0, cv::BORDER_REPLICATE);
  return left;
}

int finite_count(const cv::Mat& m) { return cv::countNonZero(m == m); }  // NaN != NaN

PseudoLabelParams params_with(Confidence measure, double keep_share) {
  PseudoLabelParams params;
  params.max_disparity = kMaxDisparity;
  params.measure = measure;
  params.keep_share = keep_share;
  return params;
}

TEST(PseudoLabels, LabelTheShiftAtTheShareKept) {
  const cv::Mat right = testing::textured_image(kWidth, kHeight, 5), left = shifted_left(right);
  for (const Confidence measure : {Confidence::peak_ratio, Confidence::left_right_difference}) {
    SCOPED_TRACE(confidence_name(measure));
    PseudoLabelParams params = params_with(measure, 1.0);
    const PseudoLabels all = pseudo_labels(left, right, params);
    ASSERT_EQ(all.disparity.size(), left.size());
    const int consistent = finite_count(all.teacher);
    EXPECT_EQ(finite_count(all.disparity), consistent);  // keeping all: the teacher where its check passes
    EXPECT_EQ(finite_count(all.confidence), consistent);
    EXPECT_GT(consistent, kWidth * kHeight * 8 / 10);

    params.keep_share = 0.4;
    const PseudoLabels some = pseudo_labels(left, right, params);
    const int kept = finite_count(some.disparity);
    EXPECT_GE(kept, consistent * 4 / 10);
    EXPECT_LE(kept, consistent * 5 / 10);  // ties at the threshold may add a few
    int right_shift = 0;
    for (auto it = some.disparity.begin<float>(); it != some.disparity.end<float>(); ++it)
      right_shift += std::abs(*it - kShift) <= 0.5f;  // NaN compares false
    EXPECT_GE(right_shift, kept * 99 / 100);
    // The kept labels are the most confident.
    float least_kept = INFINITY, most_dropped = -INFINITY;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const float c = some.confidence.at<float>(y, x);
        if (std::isnan(c)) continue;
        if (std::isfinite(some.disparity.at<float>(y, x))) least_kept = std::min(least_kept, c);
        else most_dropped = std::max(most_dropped, c);
      }
    EXPECT_GE(least_kept, most_dropped);
  }
}

// The labels within rows [0, kHeight / 2) against the rest, at half kept.
double top_half_share(const cv::Mat& labels) {
  const int top = finite_count(labels(cv::Rect(0, 0, kWidth, kHeight / 2)));
  return static_cast<double>(top) / std::max(1, finite_count(labels));
}

TEST(PseudoLabels, TexturedPixelsAreSurerThanFlatOnes) {
  // Bottom half: a flat wall under each camera's own sensor noise.
  cv::Mat right = testing::textured_image(kWidth, kHeight, 9);
  const cv::Rect bottom(0, kHeight / 2, kWidth, kHeight / 2);
  right(bottom).setTo(cv::Scalar::all(120));
  cv::Mat left = shifted_left(right);
  cv::theRNG().state = 3;
  for (cv::Mat* view : {&left, &right}) {
    cv::Mat noise(bottom.size(), CV_16SC3);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(1.5));
    cv::Mat wall;
    (*view)(bottom).convertTo(wall, CV_16SC3);
    wall += noise;
    wall.convertTo((*view)(bottom), CV_8UC3);
  }
  for (const Confidence measure : {Confidence::peak_ratio, Confidence::left_right_difference}) {
    SCOPED_TRACE(confidence_name(measure));
    EXPECT_GT(top_half_share(pseudo_labels(left, right, params_with(measure, 0.5)).disparity), 0.9);
  }
}

TEST(PseudoLabels, PeakRatioDoubtsRepeatedTexture) {
  // Bottom half: vertical stripes of period 8, which match at d and d +- 8 alike.
  cv::Mat right = testing::textured_image(kWidth, kHeight, 13);
  for (int y = kHeight / 2; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) right.at<cv::Vec3b>(y, x) = cv::Vec3b::all(x % 8 < 4 ? 60 : 190);
  EXPECT_GT(top_half_share(pseudo_labels(shifted_left(right), right, params_with(Confidence::peak_ratio, 0.5)).disparity),
            0.9);
}

TEST(PseudoLabels, RefuseParametersOutOfRange) {
  const cv::Mat image = testing::textured_image(16, 8, 1);
  PseudoLabelParams params;
  EXPECT_THROW(pseudo_labels(image, image, params), std::invalid_argument);  // no range
  params.max_disparity = 4;
  params.keep_share = 0.0;
  EXPECT_THROW(pseudo_labels(image, image, params), std::invalid_argument);
  params.keep_share = 1.5;
  EXPECT_THROW(pseudo_labels(image, image, params), std::invalid_argument);
  EXPECT_EQ(confidence_named("lrd"), Confidence::left_right_difference);
  EXPECT_EQ(confidence_named("pkrn"), std::nullopt);
}

}  // namespace
}  // namespace matchboost::training
