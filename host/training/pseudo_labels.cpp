#include "host/training/pseudo_labels.hpp"

#include "host/pipeline/disparity.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "util/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace matchboost::training {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfinite = std::numeric_limits<float>::infinity();

// The two measures of one pixel's aggregated costs `s` (d = 0 .. size - 1) whose least is
// at `winner`; LRD's `right_least`: the right view's least cost at x - winner.
float peak_ratio(std::span<const std::uint16_t> s, int winner) {
  const int n = static_cast<int>(s.size());
  float second_minimum = kInfinite, largest = 0.0f;
  for (int k = 0; k < n; ++k) {
    largest = std::max(largest, static_cast<float>(s[static_cast<std::size_t>(k)]));
    if (k == winner) continue;
    const bool below_left = k == 0 || s[static_cast<std::size_t>(k)] < s[static_cast<std::size_t>(k - 1)];
    const bool not_above_right = k == n - 1 || s[static_cast<std::size_t>(k)] <= s[static_cast<std::size_t>(k + 1)];
    if (below_left && not_above_right) second_minimum = std::min(second_minimum, static_cast<float>(s[static_cast<std::size_t>(k)]));
  }
  // One valley over the whole range: its depth is how far the costs rise from it.
  if (second_minimum == kInfinite) second_minimum = largest;
  return (second_minimum + 1.0f) / (static_cast<float>(s[static_cast<std::size_t>(winner)]) + 1.0f);
}

float left_right_difference(std::span<const std::uint16_t> s, int winner, float right_least) {
  float second = kInfinite;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (static_cast<int>(k) != winner) second = std::min(second, static_cast<float>(s[k]));
  const float least = static_cast<float>(s[static_cast<std::size_t>(winner)]);
  return (second - least) / (std::abs(least - right_least) + 1.0f);
}

cv::Mat confidence_map(const AggregatedVolume& v, const cv::Mat& teacher, Confidence measure) {
  cv::Mat confidence(v.height, v.width, CV_32FC1, cv::Scalar(kNaN));
  const auto d = static_cast<std::size_t>(v.disparities);
  parallel_for(0, v.height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    const std::uint16_t* line = v.cost.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(v.width) * d;
    // The right view's least cost at each right pixel xr: over (xr + k, k) of this row.
    std::vector<float> right_least(static_cast<std::size_t>(v.width), kInfinite);
    for (int x = 0; x < v.width; ++x)
      for (int k = 0; k < v.disparities && k <= x; ++k) {
        float& least = right_least[static_cast<std::size_t>(x - k)];
        least = std::min(least, static_cast<float>(line[static_cast<std::size_t>(x) * d + static_cast<std::size_t>(k)]));
      }
    for (int x = 0; x < v.width; ++x) {
      if (!std::isfinite(teacher.at<float>(y, x))) continue;
      const std::span<const std::uint16_t> s(line + static_cast<std::size_t>(x) * d, d);
      const int winner = static_cast<int>(std::min_element(s.begin(), s.end()) - s.begin());
      confidence.at<float>(y, x) =
          measure == Confidence::peak_ratio
              ? peak_ratio(s, winner)
              : left_right_difference(s, winner, right_least[static_cast<std::size_t>(std::max(0, x - winner))]);
    }
  });
  return confidence;
}

void check_params(const PseudoLabelParams& params) {
  if (params.max_disparity < 1) throw std::invalid_argument("pseudo-labels: the largest disparity must be at least 1");
  if (!(params.keep_share > 0.0 && params.keep_share <= 1.0))
    throw std::invalid_argument("pseudo-labels: the share of pixels kept must lie in (0, 1]");
}

}  // namespace

const char* confidence_name(Confidence measure) {
  return measure == Confidence::peak_ratio ? "pkr" : "lrd";
}

std::optional<Confidence> confidence_named(std::string_view name) {
  for (const Confidence measure : {Confidence::peak_ratio, Confidence::left_right_difference})
    if (name == confidence_name(measure)) return measure;
  return std::nullopt;
}

PseudoLabels pseudo_labels(const cv::Mat& left, const cv::Mat& right, const PseudoLabelParams& params,
                           const vk::Context* device) {
  check_params(params);  // before the census volume is built
  return pseudo_labels_from_cost(census_cost_bytes(left, right, 0, params.max_disparity + 1, params.census, device), left,
                                 params.penalties, params, device);
}

PseudoLabels pseudo_labels_from_cost(std::span<const std::uint8_t> cost, const cv::Mat& left, const SgmParams& penalties,
                                     const PseudoLabelParams& params, const vk::Context* device) {
  check_params(params);
  const int disparities = params.max_disparity + 1;
  const SgmSums aggregated = sgm_aggregated(cost, left, disparities, penalties, device);
  const AggregatedVolume volume{left.cols, left.rows, disparities, 0, aggregated};

  PseudoLabels labels;
  labels.teacher = sgm_disparity(volume);
  labels.confidence = confidence_map(volume, labels.teacher, params.measure);
  std::vector<float> ranked;
  for (auto it = labels.confidence.begin<float>(); it != labels.confidence.end<float>(); ++it)
    if (!std::isnan(*it)) ranked.push_back(*it);
  labels.disparity = cv::Mat(left.size(), CV_32FC1, cv::Scalar(kNaN));
  if (ranked.empty()) return labels;
  // The least confidence kept: order statistic of the top keep_share.
  const auto kept = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(params.keep_share * static_cast<double>(ranked.size()))));
  std::nth_element(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(kept - 1), ranked.end(), std::greater<>());
  const float threshold = ranked[kept - 1];
  labels.teacher.copyTo(labels.disparity, labels.confidence >= threshold);
  return labels;
}

}  // namespace matchboost::training
