#include "host/evaluation/baselines.hpp"

#include "host/datasets/dataset.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace matchboost::evaluation {

namespace {

void require_pair(const cv::Mat& a, const cv::Mat& b, const char* what) {
  if (a.empty() || a.type() != CV_8UC3 || b.type() != CV_8UC3 || a.size() != b.size())
    throw std::invalid_argument(std::string(what) + " expects two CV_8UC3 images of one size");
}

// OpenCV's fixed-point disparities (x16, invalid below minDisparity = 0) in pixels, NaN invalid.
cv::Mat from_fixed_point(const cv::Mat& fixed) {
  cv::Mat disparity;
  fixed.convertTo(disparity, CV_32F, 1.0 / 16.0);
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), fixed < 0);
  return disparity;
}

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat out;
  cv::cvtColor(bgr, out, cv::COLOR_BGR2GRAY);
  return out;
}

constexpr int kSpeckleWindow = 100, kSpeckleRange = 32;  // range in 1/16 px: 2 px

}  // namespace

int opencv_disparity_count(int max_disparity) {
  if (max_disparity < 0) throw std::invalid_argument("the largest disparity must be >= 0");
  return (max_disparity / 16 + 1) * 16;
}

cv::Mat sgbm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity) {
  require_pair(left, right, "sgbm_disparity");
  constexpr int block = 3, channels = 3;
  const cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, opencv_disparity_count(max_disparity), block, 8 * channels * block * block,
                             32 * channels * block * block, 1, 63, 10, kSpeckleWindow, kSpeckleRange, cv::StereoSGBM::MODE_SGBM);
  cv::Mat fixed;
  sgbm->compute(left, right, fixed);
  return from_fixed_point(fixed);
}

cv::Mat bm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity) {
  require_pair(left, right, "bm_disparity");
  const cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(opencv_disparity_count(max_disparity), 9);
  bm->setPreFilterCap(31);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setSpeckleWindowSize(kSpeckleWindow);
  bm->setSpeckleRange(kSpeckleRange);
  bm->setDisp12MaxDiff(1);
  cv::Mat fixed;
  bm->compute(grey(left), grey(right), fixed);
  return from_fixed_point(fixed);
}

const char* dis_preset_name(DisPreset preset) {
  switch (preset) {
    case DisPreset::ultrafast: return "ultrafast";
    case DisPreset::fast: return "fast";
    case DisPreset::medium: break;
  }
  return "medium";
}

cv::Mat dis_flow(const cv::Mat& first, const cv::Mat& second, DisPreset preset) {
  require_pair(first, second, "dis_flow");
  const int opencv_preset = preset == DisPreset::ultrafast ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                            : preset == DisPreset::fast    ? cv::DISOpticalFlow::PRESET_FAST
                                                           : cv::DISOpticalFlow::PRESET_MEDIUM;
  const cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(opencv_preset);
  cv::Mat flow;
  dis->calc(grey(first), grey(second), flow);
  return flow;
}

cv::Mat farneback_flow(const cv::Mat& first, const cv::Mat& second) {
  require_pair(first, second, "farneback_flow");
  cv::Mat flow;
  cv::calcOpticalFlowFarneback(grey(first), grey(second), flow, 0.5, 3, 15, 3, 5, 1.2, 0);
  return flow;
}

cv::Mat colour_difference(const cv::Mat& first, const cv::Mat& second) {
  require_pair(first, second, "colour_difference");
  cv::Mat difference(first.size(), CV_16UC1);
  for (int y = 0; y < first.rows; ++y)
    for (int x = 0; x < first.cols; ++x) {
      const cv::Vec3b a = first.at<cv::Vec3b>(y, x), b = second.at<cv::Vec3b>(y, x);
      int sum = 0;
      for (int c = 0; c < 3; ++c) sum += std::abs(int{a[c]} - int{b[c]});
      difference.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(sum);
    }
  return difference;
}

int otsu_threshold(std::span<const std::uint64_t> histogram) {
  double total = 0.0, weighted = 0.0;
  for (std::size_t level = 0; level < histogram.size(); ++level) {
    total += static_cast<double>(histogram[level]);
    weighted += static_cast<double>(level) * static_cast<double>(histogram[level]);
  }
  int best = 0;
  double best_variance = -1.0, below = 0.0, below_weighted = 0.0;
  for (std::size_t t = 0; t + 1 < histogram.size(); ++t) {  // levels <= t below, > t above
    below += static_cast<double>(histogram[t]);
    below_weighted += static_cast<double>(t) * static_cast<double>(histogram[t]);
    const double above = total - below;
    if (below == 0.0 || above == 0.0) continue;
    const double mean_gap = below_weighted / below - (weighted - below_weighted) / above;
    const double variance = below * above * mean_gap * mean_gap;  // between-class, times total^2
    if (variance > best_variance) {
      best_variance = variance;
      best = static_cast<int>(t);
    }
  }
  return best;
}

cv::Mat change_vector_otsu(const cv::Mat& first, const cv::Mat& second) {
  require_pair(first, second, "change_vector_otsu");
  cv::Mat length(first.size(), CV_16UC1);
  std::vector<std::uint64_t> histogram(443, 0);  // lengths 0 .. round(255 sqrt 3) = 442
  for (int y = 0; y < first.rows; ++y)
    for (int x = 0; x < first.cols; ++x) {
      const cv::Vec3b a = first.at<cv::Vec3b>(y, x), b = second.at<cv::Vec3b>(y, x);
      int squares = 0;
      for (int c = 0; c < 3; ++c) squares += (int{a[c]} - int{b[c]}) * (int{a[c]} - int{b[c]});
      const auto level = static_cast<std::uint16_t>(std::lround(std::sqrt(static_cast<double>(squares))));
      length.at<std::uint16_t>(y, x) = level;
      ++histogram[level];
    }
  cv::Mat out = length > otsu_threshold(histogram);
  return out;
}

cv::Mat threshold_difference(const cv::Mat& difference, int threshold) {
  if (difference.empty() || difference.type() != CV_16UC1)
    throw std::invalid_argument("threshold_difference expects a CV_16UC1 difference image");
  cv::Mat out = difference > threshold;
  return out;
}

void AbsDiffThreshold::add(const cv::Mat& difference, const cv::Mat& labels) {
  if (difference.type() != CV_16UC1 || labels.type() != CV_8UC1 || difference.size() != labels.size())
    throw std::invalid_argument("AbsDiffThreshold::add expects a CV_16UC1 difference and CV_8UC1 labels of one size");
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const unsigned char label = labels.at<unsigned char>(y, x);
      const std::size_t level = std::min<std::size_t>(difference.at<std::uint16_t>(y, x), kLevels - 1);
      if (label == datasets::kChangeYes) ++change_[level];
      else if (label == datasets::kChangeNone) ++none_[level];
    }
}

double AbsDiffThreshold::mean_recall(int threshold) const {
  // Change is predicted above the threshold: recall(change) counts levels > t,
  // recall(none) levels <= t.
  const auto at_most = [&](const std::array<std::uint64_t, kLevels>& h) {
    return std::accumulate(h.begin(), h.begin() + std::clamp(threshold + 1, 0, kLevels), std::uint64_t{0});
  };
  const std::uint64_t changes = std::accumulate(change_.begin(), change_.end(), std::uint64_t{0});
  const std::uint64_t nones = std::accumulate(none_.begin(), none_.end(), std::uint64_t{0});
  if (changes == 0 || nones == 0) return std::numeric_limits<double>::quiet_NaN();
  const double recall_change = static_cast<double>(changes - at_most(change_)) / static_cast<double>(changes);
  const double recall_none = static_cast<double>(at_most(none_)) / static_cast<double>(nones);
  return (recall_change + recall_none) / 2.0;
}

int AbsDiffThreshold::best_threshold() const {
  if (std::isnan(mean_recall(0)))
    throw std::runtime_error("choosing the colour-difference threshold needs training pixels of both classes (change and no change)");
  int best = 0;
  double best_recall = mean_recall(0);
  for (int t = 1; t < kLevels; ++t)
    if (const double r = mean_recall(t); r > best_recall) {
      best_recall = r;
      best = t;
    }
  return best;
}

}  // namespace matchboost::evaluation
