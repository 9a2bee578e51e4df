#include "host/sgm/sgm_stereo.hpp"

#include "host/pipeline/disparity.hpp"
#include "host/sgm/census_device.hpp"
#include "host/sgm/sgm_device.hpp"
#include "host/sgm/sgm_fast.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace matchboost {

namespace {

std::span<const std::uint8_t> pixels_of(const cv::Mat& grey) {
  return {grey.ptr<std::uint8_t>(), grey.total()};
}

cv::Mat grey_of(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("SGM: the images must be 8-bit, 3 channels");
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace

SgmSums sgm_aggregated(std::span<const std::uint8_t> cost, const cv::Mat& left_bgr, int disparities,
                       const SgmParams& params, const vk::Context* device) {
  const cv::Mat grey = grey_of(left_bgr);
  // Both the reference's bits (tests/sgm_test.cpp, tests/sgm_device_test.cpp).
  return device ? SgmDeviceKernel(*device).aggregate(cost, pixels_of(grey), grey.cols, grey.rows, disparities, params)
                : sgm_aggregate_fast(cost, pixels_of(grey), grey.cols, grey.rows, disparities, params);
}

cv::Mat sgm_disparity(const AggregatedVolume& volume) {
  cv::Mat disparity;
  cv::medianBlur(winner_take_all(volume), disparity, 3);
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), inverse_match_valid(volume) == 0);
  return disparity;
}

cv::Mat sgm_disparity(std::span<const std::uint8_t> cost, const cv::Mat& left_bgr, int d_min, int disparities,
                      const SgmParams& params, const vk::Context* device) {
  const SgmSums aggregated = sgm_aggregated(cost, left_bgr, disparities, params, device);
  return sgm_disparity(AggregatedVolume{left_bgr.cols, left_bgr.rows, disparities, d_min, aggregated});
}

std::vector<std::uint8_t> census_cost_bytes(const cv::Mat& left, const cv::Mat& right, int d_min, int disparities,
                                       const CensusWindow& window, const vk::Context* device) {
  if (left.size() != right.size()) throw std::invalid_argument("census: the images differ in size");
  const cv::Mat grey_left = grey_of(left), grey_right = grey_of(right);
  if (device)  // the reference's bits (tests/census_device_test.cpp)
    return CensusDeviceKernel(*device).cost_volume(pixels_of(grey_left), pixels_of(grey_right), left.cols, left.rows,
                                                   window, d_min, disparities);
  const std::vector<std::uint64_t> census_left = census_transform(pixels_of(grey_left), left.cols, left.rows, window);
  const std::vector<std::uint64_t> census_right = census_transform(pixels_of(grey_right), left.cols, left.rows, window);
  return census_cost_volume(census_left, census_right, left.cols, left.rows, d_min, disparities);
}

cv::Mat census_sgm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity, const CensusWindow& window,
                             const SgmParams& params, const vk::Context* device) {
  return sgm_disparity(census_cost_bytes(left, right, 0, max_disparity + 1, window, device), left, 0, max_disparity + 1,
                       params, device);
}

std::vector<float> census_cost(const cv::Mat& left, const cv::Mat& right, int d_min, int disparities,
                               const CensusWindow& window, const vk::Context* device) {
  const std::vector<std::uint8_t> bytes = census_cost_bytes(left, right, d_min, disparities, window, device);
  std::vector<float> cost(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    cost[i] = bytes[i] == kCensusOutside ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(bytes[i]);
  return cost;
}

CostScale cost_scale(std::span<const float> cost) {
  std::vector<float> finite;
  finite.reserve(cost.size());
  for (const float c : cost)
    if (std::isfinite(c)) finite.push_back(c);
  if (finite.empty()) return {};
  const auto order_statistic = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(finite.size() - 1));
    std::nth_element(finite.begin(), finite.begin() + k, finite.end());
    return finite[static_cast<std::size_t>(k)];
  };
  const float c0 = order_statistic(0.01), median = order_statistic(0.5);
  return {c0, median > c0 ? median - c0 : 1.0f};
}

std::vector<float> normalise_cost(std::span<const float> cost) { return normalise_cost(cost, cost_scale(cost)); }

std::vector<float> normalise_cost(std::span<const float> cost, const CostScale& scale) {
  std::vector<float> out(cost.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < cost.size(); ++i)
    if (std::isfinite(cost[i])) out[i] = 1.0f - std::exp(-std::max(0.0f, cost[i] - scale.floor) / scale.spread);
  return out;
}

std::vector<float> fuse_costs(std::span<const float> a, std::span<const float> b, float lambda) {
  if (a.size() != b.size()) throw std::invalid_argument("fusing costs: the volumes differ in size");
  std::vector<float> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = lambda * a[i] + (1.0f - lambda) * b[i];  // NaN stays NaN
  return out;
}

std::vector<std::uint8_t> sgm_cost_bytes(std::span<const float> normalised) {
  std::vector<std::uint8_t> out(normalised.size());
  for (std::size_t i = 0; i < normalised.size(); ++i)
    out[i] = std::isnan(normalised[i]) ? std::uint8_t{255}
                                       : static_cast<std::uint8_t>(std::lround(254.0f * std::clamp(normalised[i], 0.0f, 1.0f)));
  return out;
}

std::vector<std::uint8_t> fused_sgm_cost(std::span<const float> learned, const cv::Mat& left, const cv::Mat& right,
                                         int d_min, int disparities, const FusedSgmParams& params,
                                         const vk::Context* device) {
  if (!(params.learned_share >= 0.0f && params.learned_share <= 1.0f))
    throw std::invalid_argument("fused SGM: the learned cost's share must lie in [0, 1]");
  return sgm_cost_bytes(fuse_costs(normalise_cost(learned),
                                   normalise_cost(census_cost(left, right, d_min, disparities, params.census, device)),
                                   params.learned_share));
}

cv::Mat fused_sgm_disparity(std::span<const float> learned, const cv::Mat& left, const cv::Mat& right, int d_min,
                            int disparities, const FusedSgmParams& params, const vk::Context* device) {
  return sgm_disparity(fused_sgm_cost(learned, left, right, d_min, disparities, params, device), left, d_min, disparities,
                       params.penalties, device);
}

}  // namespace matchboost
