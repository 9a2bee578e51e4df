#pragma once
// From a stereo cost volume to disparities: winner-take-all with sub-pixel refinement,
// and the paper's inverse-matching validation read from the same volume.

#include <opencv2/core.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// A dense stereo cost volume: cost[(y * width + x) * disparities + k] for disparity
// d_min + k; lower is better; NaN where x - d falls outside the right image.
struct StereoVolume {
  int width = 0, height = 0, disparities = 0, d_min = 0;
  std::span<const float> cost;
  // Where candidate k of pixel (x, y) lies in `cost` (and in any volume of this layout).
  std::size_t index(int x, int y, int k) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) *
               static_cast<std::size_t>(disparities) + static_cast<std::size_t>(k);
  }
  float at(int x, int y, int k) const { return cost[index(x, y, k)]; }
};

// The aggregated volume of semi-global matching (kernels_ref/sgm.hpp), in the same layout:
// integer costs, every candidate valid. The functions below read it as they read a
// StereoVolume whose costs are these integers as floats.
struct AggregatedVolume {
  int width = 0, height = 0, disparities = 0, d_min = 0;
  std::span<const std::uint16_t> cost;
  float at(int x, int y, int k) const {
    return static_cast<float>(cost[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                    static_cast<std::size_t>(x)) * static_cast<std::size_t>(disparities) +
                                   static_cast<std::size_t>(k)]);
  }
};

// Per pixel the disparity of least cost (ties: the smaller disparity), refined by the
// vertex of the parabola through it and its two neighbours when both exist and the
// parabola is convex (the offset then lies within ±0.5). CV_32FC1; NaN where no
// candidate is valid.
cv::Mat winner_take_all(const StereoVolume& volume);
cv::Mat winner_take_all(const AggregatedVolume& volume);

// Left-right check without a second pass: the right image's best match for right pixel
// xr is the least cost over (xr + d, d) of the same volume. A left pixel is valid when
// its integer winner d lands on a right pixel whose winner is within `tolerance` of d.
// CV_8UC1, 255 valid, 0 invalid.
cv::Mat inverse_match_valid(const StereoVolume& volume, int tolerance = 1);
cv::Mat inverse_match_valid(const AggregatedVolume& volume, int tolerance = 1);

// The same matching costs seen from the right image, mirrored left-right so that they
// read as a left-reference volume of the mirrored pair (right' = flip(right) is the
// reference, left' = flip(left) the other view): cost'(x', y, k) = cost(W - 1 - x' + d, y, k)
// for d = d_min + k, NaN where that left pixel lies outside the image. Mirroring turns the
// right view's x_r -> x_r + d into x' -> x' - d, so every per-volume function here (and the
// CRF) applies unchanged. Same layout and size as volume.cost.
std::vector<float> mirrored_right_view(const StereoVolume& volume);

// Left-right consistency of two disparity maps: `left` (left reference) keeps its value
// where the right map, read at x - round(left(x)), agrees within `tolerance`; NaN elsewhere
// and where either is not finite. `right` is in the right image's own coordinates (not
// mirrored). Both CV_32FC1 of one size.
cv::Mat consistent_disparity(const cv::Mat& left, const cv::Mat& right, float tolerance = 1.0f);

}  // namespace matchboost
