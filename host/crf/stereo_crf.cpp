#include "host/crf/stereo_crf.hpp"

#include "host/crf/device_mean_field.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace matchboost {

std::vector<float> unary_from_cost(std::span<const float> cost, std::size_t labels, const cv::Mat& keep) {
  if (labels == 0 || cost.size() % labels != 0)
    throw std::invalid_argument("CRF unary: the cost volume is not pixels x " + std::to_string(labels) + " labels");
  const std::size_t pixels = cost.size() / labels;
  if (!keep.empty() && (keep.type() != CV_8UC1 || keep.total() != pixels))
    throw std::invalid_argument("CRF unary: the validity mask is not CV_8UC1 with one entry per pixel");
  const cv::Mat mask = keep.isContinuous() ? keep : keep.clone();  // a view into a larger image too
  std::vector<float> unary(cost.size());
  for (std::size_t p = 0, at = 0; p < pixels; ++p) {
    const bool use = mask.empty() || mask.data[p] != 0;
    for (std::size_t k = 0; k < labels; ++k, ++at) {
      const float c = cost[at];
      unary[at] = !use ? 0.0f : std::isfinite(c) ? kUnaryPerCost * c : INFINITY;
    }
  }
  return unary;
}

std::vector<float> stereo_unary(const StereoVolume& volume, const cv::Mat& valid) {
  if (valid.type() != CV_8UC1 || valid.cols != volume.width || valid.rows != volume.height)
    throw std::invalid_argument("stereo CRF: the validity mask is not CV_8UC1 of the volume's size");
  return unary_from_cost(volume.cost, static_cast<std::size_t>(volume.disparities), valid);
}

std::vector<float> crf_colour(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("stereo CRF: the image is not 8-bit, 3 channels");
  std::vector<float> colour;
  colour.reserve(bgr.total() * 3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      for (int c = 0; c < 3; ++c) colour.push_back(bgr.at<cv::Vec3b>(y, x)[c]);
  return colour;
}

std::vector<float> marginals_as_cost(std::span<const float> q) {
  std::vector<float> cost(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) cost[i] = q[i] > 0.0f ? -std::log(q[i]) : NAN;
  return cost;
}

StereoCrfResult regularise_stereo(const StereoVolume& volume, const cv::Mat& left_bgr, const cv::Mat& valid,
                                  const CrfParams& params, const vk::Context* device) {
  if (left_bgr.cols != volume.width || left_bgr.rows != volume.height)
    throw std::invalid_argument("stereo CRF: the image is not the volume's size");
  const std::vector<float> colour = crf_colour(left_bgr);
  const std::vector<float> unary = stereo_unary(volume, valid);
  StereoCrfResult result;
  const CrfImage image{volume.width, volume.height, colour};
  result.mean_field = device ? DeviceMeanField(*device, image, volume.disparities, params).run(unary)
                             : mean_field(image, unary, volume.disparities, params);

  const std::vector<float>& q = result.mean_field.q;
  const std::vector<float> neg_log = marginals_as_cost(q);
  result.disparity = winner_take_all({volume.width, volume.height, volume.disparities, volume.d_min, neg_log});

  result.confidence = cv::Mat(volume.height, volume.width, CV_32FC1);
  const auto labels = static_cast<std::size_t>(volume.disparities);
  const double max_entropy = std::log(static_cast<double>(std::max<std::size_t>(labels, 2)));
  for (int y = 0; y < volume.height; ++y)
    for (int x = 0; x < volume.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(volume.width) + static_cast<std::size_t>(x);
      double entropy = 0.0;
      for (std::size_t l = 0; l < labels; ++l)
        if (q[i * labels + l] > 0.0f) entropy -= q[i * labels + l] * std::log(static_cast<double>(q[i * labels + l]));
      result.confidence.at<float>(y, x) = static_cast<float>(std::clamp(1.0 - entropy / max_entropy, 0.0, 1.0));
    }
  return result;
}

cv::Mat regularise_stereo_right_view(const StereoVolume& volume, const cv::Mat& right_bgr, const CrfParams& params,
                                     const vk::Context* device) {
  if (right_bgr.cols != volume.width || right_bgr.rows != volume.height)
    throw std::invalid_argument("stereo CRF: the right image is not the volume's size");
  const std::vector<float> cost = mirrored_right_view(volume);
  const StereoVolume mirrored{volume.width, volume.height, volume.disparities, volume.d_min, cost};
  cv::Mat right_mirrored, disparity;
  cv::flip(right_bgr, right_mirrored, 1);
  cv::flip(regularise_stereo(mirrored, right_mirrored, inverse_match_valid(mirrored), params, device).disparity, disparity, 1);
  return disparity;
}

}  // namespace matchboost
