#include "host/evaluation/metrics.hpp"

#include "host/datasets/dataset.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace matchboost::evaluation {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(const cv::Mat& m, int type, const char* what) {
  if (m.empty() || m.type() != type) throw std::invalid_argument(std::string(what) + " must be a non-empty " + cv::typeToString(type) + " image");
}

void require_same_size(const cv::Mat& a, const cv::Mat& b, const char* what) {
  if (!b.empty() && a.size() != b.size()) throw std::invalid_argument(std::string(what) + " differs in size from the ground truth");
}

[[noreturn]] void missing_estimate(int x, int y) {
  throw std::invalid_argument("the estimate has no value at (" + std::to_string(x) + ", " + std::to_string(y) +
                              ") where the ground truth is known (fill its holes first)");
}

double ratio(double numerator, std::size_t count) { return count == 0 ? kNaN : numerator / static_cast<double>(count); }
double ratio(std::uint64_t numerator, std::uint64_t denominator) {
  return denominator == 0 ? kNaN : static_cast<double>(numerator) / static_cast<double>(denominator);
}

// The errors of the known pixels of one region, and what they add up to.
class RegionErrors {
 public:
  void add(float error) {
    ++pixels_;
    sum_ += error;
    for (std::size_t k = 0; k < kBadThresholds.size(); ++k)
      if (error > kBadThresholds[k]) ++bad_[k];
  }
  std::size_t pixels() const { return pixels_; }
  double mean() const { return ratio(sum_, pixels_); }
  std::array<double, 4> bad_fractions() const {
    std::array<double, 4> out{};
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = ratio(static_cast<double>(bad_[k]), pixels_);
    return out;
  }

 private:
  std::array<std::size_t, 4> bad_{};
  double sum_ = 0.0;
  std::size_t pixels_ = 0;
};

void require_optional_mask(const cv::Mat& mask, const cv::Mat& truth, const char* what) {
  if (mask.empty()) return;
  require(mask, CV_8UC1, what);
  require_same_size(truth, mask, what);
}

bool in_region(const cv::Mat& mask, int y, int x) { return !mask.empty() && mask.at<unsigned char>(y, x) != 0; }

std::array<double, 4> all_nan() { return {kNaN, kNaN, kNaN, kNaN}; }

}  // namespace

StereoScores score_disparity(const cv::Mat& estimate, const StereoTruth& truth) {
  const cv::Mat& gt_disparity = truth.disparity;
  require(gt_disparity, CV_32FC1, "the ground-truth disparity");
  require(estimate, CV_32FC1, "the estimated disparity");
  require_same_size(gt_disparity, estimate, "the estimated disparity");
  require_optional_mask(truth.nonoccluded, gt_disparity, "the non-occlusion mask");
  require_optional_mask(truth.near_discontinuities, gt_disparity, "the depth-discontinuity mask");
  RegionErrors all, noc, disc, away;
  for (int y = 0; y < gt_disparity.rows; ++y)
    for (int x = 0; x < gt_disparity.cols; ++x) {
      const float gt = gt_disparity.at<float>(y, x);
      if (!std::isfinite(gt)) continue;
      const float d = estimate.at<float>(y, x);
      if (!std::isfinite(d)) missing_estimate(x, y);
      const float error = std::abs(d - gt);
      all.add(error);
      const bool nonoccluded = in_region(truth.nonoccluded, y, x), near_edge = in_region(truth.near_discontinuities, y, x);
      if (nonoccluded) noc.add(error);
      if (near_edge) disc.add(error);
      if (nonoccluded && !near_edge) away.add(error);
    }
  StereoScores s;
  s.pixels_all = all.pixels();
  s.bad_all = all.bad_fractions();
  s.mae_all = all.mean();
  s.pixels_nonoccluded = noc.pixels();
  s.bad_nonoccluded = truth.nonoccluded.empty() ? all_nan() : noc.bad_fractions();
  s.mae_nonoccluded = truth.nonoccluded.empty() ? kNaN : noc.mean();
  s.pixels_discontinuities = disc.pixels();
  s.bad_discontinuities = truth.near_discontinuities.empty() ? all_nan() : disc.bad_fractions();
  s.pixels_away_from_edges = away.pixels();
  s.bad_away_from_edges =
      truth.nonoccluded.empty() || truth.near_discontinuities.empty() ? all_nan() : away.bad_fractions();
  return s;
}

cv::Mat end_point_error(const cv::Mat& estimate, const cv::Mat& truth) {
  require(truth, CV_32FC2, "the ground-truth flow");
  require(estimate, CV_32FC2, "the estimated flow");
  require_same_size(truth, estimate, "the estimated flow");
  cv::Mat epe(truth.size(), CV_32FC1);
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const cv::Vec2f gt = truth.at<cv::Vec2f>(y, x), f = estimate.at<cv::Vec2f>(y, x);
      float& e = epe.at<float>(y, x);
      if (!std::isfinite(gt[0]) || !std::isfinite(gt[1])) {
        e = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      if (!std::isfinite(f[0]) || !std::isfinite(f[1])) missing_estimate(x, y);
      e = std::hypot(f[0] - gt[0], f[1] - gt[1]);
    }
  return epe;
}

FlowScores score_flow(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& nonoccluded) {
  const cv::Mat epe = end_point_error(estimate, truth);
  require_optional_mask(nonoccluded, truth, "the non-occlusion mask");
  FlowScores s;
  double sum_all = 0.0, sum_noc = 0.0;
  std::size_t outliers = 0;
  for (int y = 0; y < epe.rows; ++y)
    for (int x = 0; x < epe.cols; ++x) {
      const float e = epe.at<float>(y, x);
      if (std::isnan(e)) continue;
      ++s.pixels_all;
      sum_all += e;
      const cv::Vec2f t = truth.at<cv::Vec2f>(y, x);
      if (e > kFlowOutlierPixels && e > kFlowOutlierShare * std::hypot(t[0], t[1])) ++outliers;
      if (in_region(nonoccluded, y, x)) {
        ++s.pixels_nonoccluded;
        sum_noc += e;
      }
    }
  s.epe_all = ratio(sum_all, s.pixels_all);
  s.fl_all = 100.0 * ratio(static_cast<double>(outliers), s.pixels_all);
  s.epe_nonoccluded = nonoccluded.empty() ? kNaN : ratio(sum_noc, s.pixels_nonoccluded);
  return s;
}

ChangeCounts& ChangeCounts::operator+=(const ChangeCounts& o) {
  true_change += o.true_change;
  false_change += o.false_change;
  true_none += o.true_none;
  false_none += o.false_none;
  return *this;
}

ChangeCounts count_change(const cv::Mat& predicted, const cv::Mat& truth) {
  require(truth, CV_8UC1, "the change labels");
  require(predicted, CV_8UC1, "the predicted change");
  require_same_size(truth, predicted, "the predicted change");
  ChangeCounts c;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const unsigned char gt = truth.at<unsigned char>(y, x);
      if (gt == datasets::kChangeUnknown) continue;
      if (gt != datasets::kChangeNone && gt != datasets::kChangeYes)
        throw std::invalid_argument("change label " + std::to_string(gt) + " at (" + std::to_string(x) + ", " +
                                    std::to_string(y) + ") is none of none, yes, unknown");
      const bool says_change = predicted.at<unsigned char>(y, x) != 0, is_change = gt == datasets::kChangeYes;
      if (says_change) ++(is_change ? c.true_change : c.false_change);
      else ++(is_change ? c.false_none : c.true_none);
    }
  return c;
}

ChangeScores change_scores(const ChangeCounts& c) {
  ChangeScores s;
  const std::uint64_t total = c.true_change + c.false_change + c.true_none + c.false_none;
  s.accuracy = ratio(c.true_change + c.true_none, total);
  s.recall_change = ratio(c.true_change, c.true_change + c.false_none);
  s.recall_none = ratio(c.true_none, c.true_none + c.false_change);
  s.precision_change = ratio(c.true_change, c.true_change + c.false_change);
  s.precision_none = ratio(c.true_none, c.true_none + c.false_none);
  s.mean_recall = (s.recall_change + s.recall_none) / 2.0;
  s.mean_precision = (s.precision_change + s.precision_none) / 2.0;
  s.f1_change = ratio(2 * c.true_change, 2 * c.true_change + c.false_change + c.false_none);
  s.iou_change = ratio(c.true_change, c.true_change + c.false_change + c.false_none);
  // Chance agreement: the two classes' predicted and true shares multiplied, summed.
  const double n = static_cast<double>(total);
  const double chance = total == 0 ? 0.0
                                   : (static_cast<double>(c.true_change + c.false_change) * static_cast<double>(c.true_change + c.false_none) +
                                      static_cast<double>(c.true_none + c.false_none) * static_cast<double>(c.true_none + c.false_change)) /
                                         (n * n);
  s.kappa = chance < 1.0 ? (s.accuracy - chance) / (1.0 - chance) : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace matchboost::evaluation
