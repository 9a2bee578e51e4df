// The error measures, the KITTI devkit's hole filling, nearest-known ground-truth
// scaling and the change baseline's threshold choice, on values worked out by hand.

#include "host/datasets/dataset.hpp"
#include "host/datasets/scaling.hpp"
#include "host/evaluation/baselines.hpp"
#include "host/evaluation/hole_filling.hpp"
#include "host/evaluation/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace matchboost::evaluation {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat row(std::vector<float> values) { return cv::Mat(values, true).reshape(1, 1); }

TEST(StereoMetrics, BadRatesAndErrorsOverNonOccludedAndAllKnownPixels) {
  // Errors 0, 1.5, 2.5, 3.5, 5 at known pixels; the sixth pixel is unknown.
  const cv::Mat truth = row({10, 10, 10, 10, 10, kNaN});
  const cv::Mat estimate = row({10, 11.5f, 7.5f, 13.5f, 15, 99});
  cv::Mat nonocc = (cv::Mat_<unsigned char>(1, 6) << 255, 255, 255, 0, 0, 255);
  const StereoScores s = score_disparity(estimate, {truth, nonocc, {}});
  EXPECT_EQ(s.pixels_all, 5u);
  EXPECT_EQ(s.pixels_nonoccluded, 3u);
  // > 1: 4 of 5; > 2: 3; > 3: 2; > 4: 1.
  EXPECT_DOUBLE_EQ(s.bad_all[0], 0.8);
  EXPECT_DOUBLE_EQ(s.bad_all[1], 0.6);
  EXPECT_DOUBLE_EQ(s.bad_all[2], 0.4);
  EXPECT_DOUBLE_EQ(s.bad_all[3], 0.2);
  // Non-occluded errors 0, 1.5, 2.5.
  EXPECT_DOUBLE_EQ(s.bad_nonoccluded[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_nonoccluded[1], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_nonoccluded[2], 0.0);
  EXPECT_DOUBLE_EQ(s.mae_all, 12.5 / 5.0);
  EXPECT_DOUBLE_EQ(s.mae_nonoccluded, 4.0 / 3.0);

  EXPECT_TRUE(std::isnan(s.bad_discontinuities[1]));  // no discontinuity mask

  const StereoScores no_mask = score_disparity(estimate, {truth, {}, {}});
  EXPECT_TRUE(std::isnan(no_mask.bad_nonoccluded[1]));
  EXPECT_DOUBLE_EQ(no_mask.bad_all[1], 0.6);
  // A hole where the truth is known must be filled first.
  EXPECT_THROW(score_disparity(row({10, kNaN, 10, 10, 10, 10}), {truth, nonocc, {}}), std::invalid_argument);
}

// Away from depth edges: non-occluded pixels outside the discontinuity mask, NaN unless
// the dataset has both masks.
TEST(StereoMetrics, BadRatesAwayFromDepthEdges) {
  // Errors 0, 1.5, 2.5, 3.5, 5; non-occluded are the first four, near an edge the second.
  const cv::Mat truth = row({10, 10, 10, 10, 10, kNaN});
  const cv::Mat estimate = row({10, 11.5f, 7.5f, 13.5f, 15, 99});
  const cv::Mat nonocc = (cv::Mat_<unsigned char>(1, 6) << 255, 255, 255, 255, 0, 255);
  const cv::Mat disc = (cv::Mat_<unsigned char>(1, 6) << 0, 255, 0, 0, 0, 0);
  const StereoScores s = score_disparity(estimate, {truth, nonocc, disc});
  EXPECT_EQ(s.pixels_away_from_edges, 3u);  // errors 0, 2.5, 3.5
  EXPECT_DOUBLE_EQ(s.bad_away_from_edges[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_away_from_edges[2], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_away_from_edges[3], 0.0);
  EXPECT_TRUE(std::isnan(score_disparity(estimate, {truth, nonocc, {}}).bad_away_from_edges[1]));
  EXPECT_TRUE(std::isnan(score_disparity(estimate, {truth, {}, disc}).bad_away_from_edges[1]));
}

TEST(StereoMetrics, BadRatesNearDepthDiscontinuities) {
  // Errors 0, 1.5, 2.5, 3.5, 5 at known pixels; the sixth pixel, unknown, is in the mask
  // too and must not count.
  const cv::Mat truth = row({10, 10, 10, 10, 10, kNaN});
  const cv::Mat estimate = row({10, 11.5f, 7.5f, 13.5f, 15, 99});
  const cv::Mat disc = (cv::Mat_<unsigned char>(1, 6) << 0, 255, 0, 255, 255, 255);
  const StereoScores s = score_disparity(estimate, {truth, {}, disc});
  EXPECT_EQ(s.pixels_discontinuities, 3u);
  // Errors there 1.5, 3.5, 5: > 1 all three, > 2 and > 3 two, > 4 one.
  EXPECT_DOUBLE_EQ(s.bad_discontinuities[0], 1.0);
  EXPECT_DOUBLE_EQ(s.bad_discontinuities[1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_discontinuities[2], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_discontinuities[3], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad_all[1], 0.6);  // the other regions do not move
  EXPECT_TRUE(std::isnan(s.bad_nonoccluded[1]));
  // A mask of another size, or not 8-bit, is refused.
  EXPECT_THROW(score_disparity(estimate, {truth, {}, cv::Mat(1, 5, CV_8UC1, cv::Scalar(0))}), std::invalid_argument);
  EXPECT_THROW(score_disparity(estimate, {truth, {}, cv::Mat(1, 6, CV_32FC1, cv::Scalar(0))}), std::invalid_argument);
}

TEST(FlowMetrics, EndPointErrorMeanOverKnownPixels) {
  cv::Mat truth(1, 3, CV_32FC2), estimate(1, 3, CV_32FC2);
  truth.at<cv::Vec2f>(0, 0) = {0, 0};
  estimate.at<cv::Vec2f>(0, 0) = {3, 4};  // EPE 5
  truth.at<cv::Vec2f>(0, 1) = {1, 1};
  estimate.at<cv::Vec2f>(0, 1) = {1, 2};  // EPE 1
  truth.at<cv::Vec2f>(0, 2) = {kNaN, kNaN};
  estimate.at<cv::Vec2f>(0, 2) = {100, 100};
  const cv::Mat nonocc = (cv::Mat_<unsigned char>(1, 3) << 0, 255, 255);
  const FlowScores s = score_flow(estimate, truth, nonocc);
  EXPECT_DOUBLE_EQ(s.epe_all, 3.0);
  EXPECT_DOUBLE_EQ(s.epe_nonoccluded, 1.0);
  EXPECT_EQ(s.pixels_all, 2u);
  EXPECT_TRUE(std::isnan(end_point_error(estimate, truth).at<float>(0, 2)));
}

// KITTI's Fl: an outlier is off by more than 3 px and more than 5 % of the true length.
TEST(FlowMetrics, OutliersAreOffByThreePixelsAndFivePercent) {
  // truth lengths 10, 100, 10, 10; errors 4 (outlier), 4 (4 % of 100: not), 2 (not), 3.5 (outlier)
  const cv::Mat truth = (cv::Mat_<cv::Vec2f>(1, 5) << cv::Vec2f(10, 0), cv::Vec2f(0, 100), cv::Vec2f(6, 8),
                         cv::Vec2f(-10, 0), cv::Vec2f(kNaN, kNaN));
  const cv::Mat estimate = (cv::Mat_<cv::Vec2f>(1, 5) << cv::Vec2f(14, 0), cv::Vec2f(0, 104), cv::Vec2f(6, 10),
                            cv::Vec2f(-10, 3.5f), cv::Vec2f(50, 50));
  const FlowScores s = score_flow(estimate, truth, {});
  EXPECT_DOUBLE_EQ(s.fl_all, 50.0);
  EXPECT_EQ(s.pixels_all, 4u);
}

TEST(ChangeMetrics, AccuracyRecallPrecisionPerClass) {
  using datasets::kChangeNone, datasets::kChangeYes, datasets::kChangeUnknown;
  // truth:     Y Y Y N N N N N ?   predicted: Y Y N Y N N N N Y
  const cv::Mat truth = (cv::Mat_<unsigned char>(1, 9) << kChangeYes, kChangeYes, kChangeYes, kChangeNone, kChangeNone,
                         kChangeNone, kChangeNone, kChangeNone, kChangeUnknown);
  const cv::Mat predicted = (cv::Mat_<unsigned char>(1, 9) << 255, 255, 0, 255, 0, 0, 0, 0, 255);
  const ChangeCounts c = count_change(predicted, truth);
  EXPECT_EQ(c.true_change, 2u);
  EXPECT_EQ(c.false_none, 1u);
  EXPECT_EQ(c.false_change, 1u);
  EXPECT_EQ(c.true_none, 4u);
  const ChangeScores s = change_scores(c);
  EXPECT_DOUBLE_EQ(s.accuracy, 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.recall_change, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.recall_none, 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.mean_recall, (2.0 / 3.0 + 0.8) / 2.0);
  EXPECT_DOUBLE_EQ(s.precision_change, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision_none, 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.f1_change, 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.iou_change, 2.0 / 4.0);
  // Chance agreement (3 x 3 + 5 x 5) / 64 = 17 / 32: kappa (3/4 - 17/32) / (15/32) = 7 / 15.
  EXPECT_NEAR(s.kappa, 7.0 / 15.0, 1e-12);
  EXPECT_TRUE(std::isnan(change_scores(ChangeCounts{0, 0, 5, 0}).kappa));  // all one class: chance agreement 1
  ChangeCounts pooled = c;
  pooled += c;
  EXPECT_EQ(pooled.true_none, 8u);
  EXPECT_TRUE(std::isnan(change_scores(ChangeCounts{0, 0, 5, 0}).recall_change));  // no changed pixel
}

// Otsu's threshold on a two-mode histogram lies between the modes; change-vector analysis
// marks the pixels whose colour moved far (a bright square on a dark, slightly noisy scene).
TEST(ChangeBaselines, OtsuSplitsTwoModesAndChangeVectorsFindTheSquare) {
  std::vector<std::uint64_t> histogram(100, 0);
  histogram[10] = 50;
  histogram[12] = 30;
  histogram[80] = 20;
  histogram[83] = 10;
  const int t = otsu_threshold(histogram);
  EXPECT_GE(t, 12);
  EXPECT_LT(t, 80);
  cv::Mat before(20, 30, CV_8UC3), after;
  cv::randu(before, cv::Scalar::all(40), cv::Scalar::all(48));
  after = before.clone();
  after(cv::Rect(5, 4, 8, 6)) += cv::Scalar(150, 160, 170);
  const cv::Mat changed = change_vector_otsu(before, after);
  ASSERT_EQ(changed.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(changed), 8 * 6);
  EXPECT_EQ(cv::countNonZero(changed(cv::Rect(5, 4, 8, 6))), 8 * 6);
  EXPECT_THROW(change_vector_otsu(before, cv::Mat(10, 10, CV_8UC3)), std::invalid_argument);
}

TEST(HoleFilling, KittiDevkitRule) {
  // Interior runs take the smaller bounding disparity, border runs their neighbour.
  const cv::Mat filled = fill_disparity_holes(row({kNaN, 5, kNaN, kNaN, 9, 7, kNaN, 3, kNaN, kNaN}));
  const std::vector<float> expected{5, 5, 5, 5, 9, 7, 3, 3, 3, 3};
  for (int x = 0; x < 10; ++x) EXPECT_FLOAT_EQ(filled.at<float>(0, x), expected[static_cast<std::size_t>(x)]) << x;
  // A row without any valid pixel takes its column's nearest valid value above or below.
  cv::Mat m = (cv::Mat_<float>(3, 2) << kNaN, kNaN, 4, kNaN, 6, 8);
  const cv::Mat f = fill_disparity_holes(m);
  EXPECT_FLOAT_EQ(f.at<float>(0, 0), 4);
  EXPECT_FLOAT_EQ(f.at<float>(0, 1), 4);  // row 1 filled first (4), then the column
  EXPECT_FLOAT_EQ(f.at<float>(1, 1), 4);
  EXPECT_FLOAT_EQ(f.at<float>(2, 1), 8);
  // Nothing valid: 0, scored as a wrong disparity.
  EXPECT_FLOAT_EQ(fill_disparity_holes(row({kNaN, kNaN})).at<float>(0, 1), 0.0f);
}

TEST(GroundTruthScaling, NearestKnownPixelNeverAveraged) {
  // 4x2 -> 2x1: each output pixel covers a 2x2 block.
  cv::Mat d = (cv::Mat_<float>(2, 4) << kNaN, 8, 2, 4, kNaN, kNaN, 6, kNaN);
  const cv::Mat half = datasets::scale_disparity(d, {2, 1});
  EXPECT_FLOAT_EQ(half.at<float>(0, 0), 4.0f);  // the only known pixel, 8 x 0.5
  // Block 2: known 2 (0,2), 4 (0,3), 6 (1,2) are equally near the centre: the first in row order.
  EXPECT_FLOAT_EQ(half.at<float>(0, 1), 1.0f);
  const cv::Mat unknown = (cv::Mat_<float>(2, 2) << kNaN, kNaN, kNaN, kNaN);
  EXPECT_TRUE(std::isnan(datasets::scale_disparity(unknown, {1, 1}).at<float>(0, 0)));
  // Enlarging: nearest pixel, disparities doubled; flow scaled per axis.
  const cv::Mat doubled = datasets::scale_disparity((cv::Mat_<float>(1, 2) << 1, 3), {4, 2});
  EXPECT_FLOAT_EQ(doubled.at<float>(1, 0), 2.0f);
  EXPECT_FLOAT_EQ(doubled.at<float>(1, 3), 6.0f);
  cv::Mat flow(2, 2, CV_32FC2, cv::Scalar(2.0f, -4.0f));
  EXPECT_EQ(datasets::scale_flow(flow, {1, 2}).at<cv::Vec2f>(1, 0), cv::Vec2f(1.0f, -4.0f));
  // Labels: unknown loses to any known label in the footprint.
  const cv::Mat labels = (cv::Mat_<unsigned char>(2, 2) << datasets::kChangeUnknown, datasets::kChangeUnknown,
                          datasets::kChangeUnknown, datasets::kChangeYes);
  EXPECT_EQ(datasets::scale_labels(labels, {1, 1}, datasets::kChangeUnknown).at<unsigned char>(0, 0), datasets::kChangeYes);
  EXPECT_EQ(datasets::scaled_size({1282, 1110}, 1.0 / 3.0), cv::Size(427, 370));
  EXPECT_THROW(datasets::scaled_size({4, 4}, 0.0), std::invalid_argument);
}

TEST(AbsDiffBaseline, ThresholdMaximisesMeanPerClassRecall) {
  // No change at differences 0..9 (one pixel each), change at 5..14: the best split puts
  // change above 9 or just at the overlap; mean recall at t: (#change > t / 10 + #none <= t / 10) / 2.
  cv::Mat difference(1, 20, CV_16UC1), labels(1, 20, CV_8UC1);
  for (int i = 0; i < 10; ++i) {
    difference.at<std::uint16_t>(0, i) = static_cast<std::uint16_t>(i);
    labels.at<unsigned char>(0, i) = datasets::kChangeNone;
    difference.at<std::uint16_t>(0, 10 + i) = static_cast<std::uint16_t>(5 + i);
    labels.at<unsigned char>(0, 10 + i) = datasets::kChangeYes;
  }
  AbsDiffThreshold chooser;
  chooser.add(difference, labels);
  // t = 4: change all 10 > 4, none 5 of 10 <= 4 -> 0.75; t = 9: change 5, none 10 -> 0.75;
  // t = 6: change 8 (7..14), none 7 (0..6) -> 0.75; every t in 4..9 ties: the smallest wins.
  EXPECT_DOUBLE_EQ(chooser.mean_recall(4), 0.75);
  EXPECT_DOUBLE_EQ(chooser.mean_recall(3), (1.0 + 0.4) / 2.0);
  EXPECT_EQ(chooser.best_threshold(), 4);
  const cv::Mat a(1, 2, CV_8UC3, cv::Scalar(10, 20, 30)), b(1, 2, CV_8UC3, cv::Scalar(13, 10, 30));
  EXPECT_EQ(colour_difference(a, b).at<std::uint16_t>(0, 1), 13);
  EXPECT_EQ(threshold_difference(colour_difference(a, b), 12).at<unsigned char>(0, 0), 255);
  EXPECT_THROW(AbsDiffThreshold().best_threshold(), std::runtime_error);
}

TEST(StereoBaselines, RecoverAShiftedTexture) {
  // A textured right image and the left one shifted by 5 px: both OpenCV matchers find 5.
  cv::Mat right(48, 96, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(right, cv::RNG::UNIFORM, 0, 256);
  cv::Mat left(right.size(), right.type(), cv::Scalar::all(0));
  right(cv::Rect(0, 0, 91, 48)).copyTo(left(cv::Rect(5, 0, 91, 48)));
  EXPECT_EQ(opencv_disparity_count(15), 16);
  EXPECT_EQ(opencv_disparity_count(16), 32);
  for (const cv::Mat& d : {sgbm_disparity(left, right, 15), bm_disparity(left, right, 15)}) {
    ASSERT_EQ(d.type(), CV_32FC1);
    EXPECT_NEAR(d.at<float>(24, 60), 5.0f, 0.0625f);
    EXPECT_TRUE(std::isnan(d.at<float>(24, 2)));  // x - d leaves the right image
  }
  cv::Mat second;
  cv::Mat shifted(right.size(), right.type(), cv::Scalar::all(0));
  right(cv::Rect(0, 0, 93, 48)).copyTo(shifted(cv::Rect(3, 0, 93, 48)));
  const cv::Mat flow = dis_flow(right, shifted);
  EXPECT_NEAR(flow.at<cv::Vec2f>(24, 48)[0], 3.0f, 0.5f);
}

}  // namespace
}  // namespace matchboost::evaluation
