#pragma once
// The standard error measures of the three problems, computed on the pixels that have
// ground truth (NaN disparity / flow and kChangeUnknown labels are skipped):
//  * stereo (Scharstein & Szeliski 2002; KITTI): the fraction of bad pixels, |d - d_gt|
//    above 1, 2, 3 and 4 px, and the mean absolute error, over non-occluded and over all
//    known pixels; the bad-pixel fractions also near depth discontinuities, the third
//    region of the Middlebury v2 table (its disc.png), where window matchers fatten, and
//    away from them (non-occluded, outside disc.png), where a matcher's own evidence is
//    measured without the fattening;
//  * flow (Baker et al. 2011): the end-point error |f - f_gt|, its mean;
//  * change: the paper's TimeLapse measures (pixel accuracy, and per class, change and no
//    change, recall and precision with their averages), and those change-detection work
//    reports: the change class's F1 and IoU, and Cohen's kappa.
// An estimate must be dense where ground truth is known (fill holes first:
// hole_filling.hpp); a missing value there is std::invalid_argument.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace matchboost::evaluation {

inline constexpr std::array<float, 4> kBadThresholds{1.0f, 2.0f, 3.0f, 4.0f};

// One stereo pair's ground truth as it is scored: the disparity (CV_32FC1, NaN unknown)
// and the regions its masks mark (CV_8UC1, non-zero = in the region, of the disparity's
// size; empty = the dataset does not provide it).
struct StereoTruth {
  cv::Mat disparity;
  cv::Mat nonoccluded;
  cv::Mat near_discontinuities;  // non-occluded pixels near a depth discontinuity
};

struct StereoScores {
  // bad[k]: fraction of pixels with |d - d_gt| > kBadThresholds[k]. A region's figures are
  // NaN when the dataset has no mask for it.
  std::array<double, 4> bad_nonoccluded{}, bad_all{}, bad_discontinuities{};
  std::array<double, 4> bad_away_from_edges{};  // non-occluded, not near a discontinuity: needs both masks
  double mae_nonoccluded = 0.0, mae_all = 0.0;
  std::size_t pixels_nonoccluded = 0, pixels_all = 0, pixels_discontinuities = 0, pixels_away_from_edges = 0;
};

// estimate: CV_32FC1 disparities of the truth's size.
StereoScores score_disparity(const cv::Mat& estimate, const StereoTruth& truth);

// KITTI's flow outlier (Fl): an end-point error above both 3 px and 5 % of the true
// flow's length.
inline constexpr double kFlowOutlierPixels = 3.0, kFlowOutlierShare = 0.05;

struct FlowScores {
  double epe_all = 0.0, epe_nonoccluded = 0.0;  // mean end-point error; nonoccluded NaN without a mask
  double fl_all = 0.0;                          // % of known pixels that are outliers (KITTI's Fl-all)
  std::size_t pixels_all = 0, pixels_nonoccluded = 0;
};

// Per pixel |estimate - truth| (CV_32FC1), NaN where the truth is unknown.
cv::Mat end_point_error(const cv::Mat& estimate, const cv::Mat& truth);
// estimate, truth: CV_32FC2 (u, v); nonoccluded as for stereo.
FlowScores score_flow(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& nonoccluded);

// The confusion counts of a binary change decision; they add up over pairs.
struct ChangeCounts {
  std::uint64_t true_change = 0, false_change = 0, true_none = 0, false_none = 0;
  ChangeCounts& operator+=(const ChangeCounts& o);
};

// predicted: CV_8UC1, non-zero = change; truth: datasets' kChangeNone / kChangeYes /
// kChangeUnknown labels.
ChangeCounts count_change(const cv::Mat& predicted, const cv::Mat& truth);

struct ChangeScores {
  double accuracy = 0.0;
  double recall_change = 0.0, recall_none = 0.0, mean_recall = 0.0;
  double precision_change = 0.0, precision_none = 0.0, mean_precision = 0.0;
  double f1_change = 0.0;   // 2 TP / (2 TP + FP + FN)
  double iou_change = 0.0;  // TP / (TP + FP + FN)
  double kappa = 0.0;       // (accuracy - chance agreement) / (1 - chance agreement)
};

// A ratio whose denominator is zero (no pixel of a class, or none predicted) is NaN, and
// so is an average over it.
ChangeScores change_scores(const ChangeCounts& counts);

}  // namespace matchboost::evaluation
