#include "host/pipeline/disparity.hpp"

#include "host/pipeline/sub_pixel.hpp"
#include "util/parallel.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace matchboost {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Index of the least finite cost of pixel (x, y), or -1.
template <typename Volume>
int best_index(const Volume& v, int x, int y) {
  int best = -1;
  float best_cost = 0.0f;
  for (int k = 0; k < v.disparities; ++k) {
    const float c = v.at(x, y, k);
    if (std::isfinite(c) && (best < 0 || c < best_cost)) {
      best = k;
      best_cost = c;
    }
  }
  return best;
}

template <typename Volume>
cv::Mat winner_take_all_of(const Volume& v) {
  cv::Mat disparity(v.height, v.width, CV_32FC1);
  parallel_for(0, v.height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < v.width; ++x) {
      const int k = best_index(v, x, y);
      float d = kNaN;
      if (k >= 0) {
        d = static_cast<float>(v.d_min + k);
        if (k > 0 && k + 1 < v.disparities) d += parabola_vertex_offset(v.at(x, y, k - 1), v.at(x, y, k), v.at(x, y, k + 1));
      }
      disparity.at<float>(y, x) = d;
    }
  });
  return disparity;
}

template <typename Volume>
cv::Mat inverse_match_valid_of(const Volume& v, int tolerance) {
  cv::Mat valid(v.height, v.width, CV_8UC1, cv::Scalar(0));
  parallel_for(0, v.height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    // The right image's winners along this row, from the same volume. Visited in the
    // volume's order (left pixel, then disparity) rather than per right pixel, which would
    // stride through the row; a right pixel still meets its disparities in ascending order,
    // so a strict < keeps the smallest of equal costs, as winner_take_all does.
    std::vector<int> right_best(static_cast<std::size_t>(v.width), -1);
    std::vector<float> best_cost(static_cast<std::size_t>(v.width), 0.0f);
    for (int xl = 0; xl < v.width; ++xl)
      for (int k = 0; k < v.disparities; ++k) {
        const int xr = xl - v.d_min - k;
        if (xr < 0 || xr >= v.width) continue;
        const float c = v.at(xl, y, k);
        const auto r = static_cast<std::size_t>(xr);
        if (std::isfinite(c) && (right_best[r] < 0 || c < best_cost[r])) {
          right_best[r] = k;
          best_cost[r] = c;
        }
      }
    for (int x = 0; x < v.width; ++x) {
      const int k = best_index(v, x, y);
      if (k < 0) continue;
      const int xr = x - (v.d_min + k);
      if (xr < 0 || xr >= v.width) continue;
      const int back = right_best[static_cast<std::size_t>(xr)];
      if (back >= 0 && std::abs(back - k) <= tolerance) valid.at<std::uint8_t>(y, x) = 255;
    }
  });
  return valid;
}

}  // namespace

cv::Mat winner_take_all(const StereoVolume& volume) { return winner_take_all_of(volume); }
cv::Mat winner_take_all(const AggregatedVolume& volume) { return winner_take_all_of(volume); }
cv::Mat inverse_match_valid(const StereoVolume& volume, int tolerance) { return inverse_match_valid_of(volume, tolerance); }
cv::Mat inverse_match_valid(const AggregatedVolume& volume, int tolerance) {
  return inverse_match_valid_of(volume, tolerance);
}

std::vector<float> mirrored_right_view(const StereoVolume& v) {
  std::vector<float> mirrored(v.cost.size(), kNaN);
  parallel_for(0, v.height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < v.width; ++x)
      for (int k = 0; k < v.disparities; ++k) {
        const int xl = v.width - 1 - x + v.d_min + k;
        if (xl >= 0 && xl < v.width) mirrored[v.index(x, y, k)] = v.at(xl, y, k);
      }
  });
  return mirrored;
}

cv::Mat consistent_disparity(const cv::Mat& left, const cv::Mat& right, float tolerance) {
  if (left.type() != CV_32FC1 || right.type() != CV_32FC1 || left.size() != right.size())
    throw std::invalid_argument("left-right check: the disparity maps are not CV_32FC1 of one size");
  cv::Mat checked(left.size(), CV_32FC1, cv::Scalar(kNaN));
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const float d = left.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      const int xr = x - static_cast<int>(std::lround(d));
      if (xr < 0 || xr >= left.cols) continue;
      const float back = right.at<float>(y, xr);
      if (std::isfinite(back) && std::abs(back - d) <= tolerance) checked.at<float>(y, x) = d;
    }
  return checked;
}

}  // namespace matchboost
