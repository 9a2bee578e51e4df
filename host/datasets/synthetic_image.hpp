#pragma once
// Generated inputs, for when no images are given (`matchboost verify`) and for tests:
// the same pixels for a seed on every run.

#include <opencv2/core.hpp>

#include <cstdint>
#include <utility>

namespace matchboost {

// Smoothed colour noise (uniform 8-bit noise, Gaussian sigma 1.5): texture at several
// scales, so every descriptor varies. CV_8UC3.
cv::Mat textured_image(int width, int height, std::uint64_t seed);

// A rectified pair: a textured left image and the right image it implies for a constant
// disparity `shift` (right(x) = left(x + shift), reflected at the border).
std::pair<cv::Mat, cv::Mat> synthetic_stereo_pair(int width, int height, int shift, std::uint64_t seed);

}  // namespace matchboost
