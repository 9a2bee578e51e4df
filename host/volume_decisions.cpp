#include "host/volume_decisions.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost {

cv::Mat flow_winner_take_all(std::span<const float> cost, int width, int height,
                             std::span<const CandidateOffset> candidates) {
  const std::size_t n = candidates.size();
  if (cost.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * n)
    throw std::invalid_argument("flow winner-take-all: the volume does not hold width x height x candidates costs");
  cv::Mat flow(height, width, CV_32FC2, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  const float* pixel = cost.data();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x, pixel += n) {
      std::size_t best = n;
      for (std::size_t c = 0; c < n; ++c)
        if (std::isfinite(pixel[c]) && (best == n || pixel[c] < pixel[best])) best = c;
      if (best < n)
        flow.at<cv::Vec2f>(y, x) = {static_cast<float>(candidates[best].dx), static_cast<float>(candidates[best].dy)};
    }
  return flow;
}

cv::Mat change_probability(std::span<const float> cost, int width, int height) {
  if (cost.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw std::invalid_argument("change probability: the volume does not hold one cost per pixel");
  cv::Mat p(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double h = -static_cast<double>(cost[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]);
      p.at<float>(y, x) = static_cast<float>(1.0 / (1.0 + std::exp(2.0 * h)));
    }
  return p;
}

}  // namespace matchboost
