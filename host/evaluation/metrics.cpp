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

}  // namespace

StereoScores score_disparity(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& nonoccluded) {
  require(truth, CV_32FC1, "the ground-truth disparity");
  require(estimate, CV_32FC1, "the estimated disparity");
  require_same_size(truth, estimate, "the estimated disparity");
  require_same_size(truth, nonoccluded, "the non-occlusion mask");
  if (!nonoccluded.empty()) require(nonoccluded, CV_8UC1, "the non-occlusion mask");
  std::array<std::size_t, 4> bad_all{}, bad_noc{};
  double error_all = 0.0, error_noc = 0.0;
  StereoScores s;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const float gt = truth.at<float>(y, x);
      if (!std::isfinite(gt)) continue;
      const float d = estimate.at<float>(y, x);
      if (!std::isfinite(d)) missing_estimate(x, y);
      const float error = std::abs(d - gt);
      const bool noc = !nonoccluded.empty() && nonoccluded.at<unsigned char>(y, x) != 0;
      ++s.pixels_all;
      error_all += error;
      if (noc) {
        ++s.pixels_nonoccluded;
        error_noc += error;
      }
      for (std::size_t k = 0; k < kBadThresholds.size(); ++k)
        if (error > kBadThresholds[k]) {
          ++bad_all[k];
          if (noc) ++bad_noc[k];
        }
    }
  for (std::size_t k = 0; k < kBadThresholds.size(); ++k) {
    s.bad_all[k] = ratio(static_cast<double>(bad_all[k]), s.pixels_all);
    s.bad_nonoccluded[k] = nonoccluded.empty() ? kNaN : ratio(static_cast<double>(bad_noc[k]), s.pixels_nonoccluded);
  }
  s.mae_all = ratio(error_all, s.pixels_all);
  s.mae_nonoccluded = nonoccluded.empty() ? kNaN : ratio(error_noc, s.pixels_nonoccluded);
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
  require_same_size(truth, nonoccluded, "the non-occlusion mask");
  if (!nonoccluded.empty()) require(nonoccluded, CV_8UC1, "the non-occlusion mask");
  FlowScores s;
  double sum_all = 0.0, sum_noc = 0.0;
  for (int y = 0; y < epe.rows; ++y)
    for (int x = 0; x < epe.cols; ++x) {
      const float e = epe.at<float>(y, x);
      if (std::isnan(e)) continue;
      ++s.pixels_all;
      sum_all += e;
      if (!nonoccluded.empty() && nonoccluded.at<unsigned char>(y, x) != 0) {
        ++s.pixels_nonoccluded;
        sum_noc += e;
      }
    }
  s.epe_all = ratio(sum_all, s.pixels_all);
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
  return s;
}

}  // namespace matchboost::evaluation
