#pragma once
// Resizing a pair and its ground truth together (load_pair's `scale`, `matchboost stereo
// --scale`). Images are resampled; ground truth is never averaged: each output pixel
// takes the value of one known source pixel, so unknown pixels do not bleed into known
// ones and depth edges stay sharp.

#include <opencv2/core.hpp>

#include <vector>

namespace matchboost::datasets {

// round(width * scale) x round(height * scale), at least 1 x 1. std::invalid_argument
// unless scale is finite and positive.
cv::Size scaled_size(cv::Size size, double scale);

// INTER_AREA when shrinking (no aliasing), INTER_LINEAR when enlarging, a copy when the
// size is unchanged.
cv::Mat resize_image(const cv::Mat& image, cv::Size size);

// For each pixel of an image of `size`, the index (y * width + x) into `known` (CV_8UC1,
// non-zero = known) of the known source pixel whose centre is nearest the centre of the
// output pixel's footprint, among the source pixels the footprint touches (ties: the
// first in row order); -1 where the footprint holds no known pixel.
std::vector<int> nearest_known_sources(const cv::Mat& known, cv::Size size);

// 255 where every channel of a float image is finite, else 0 (CV_8UC1).
cv::Mat finite_mask(const cv::Mat& values);

// Ground truth resized through nearest_known_sources. Disparities (CV_32FC1, NaN
// unknown) are multiplied by the width ratio, flow (CV_32FC2) by the width and height
// ratios (each equal to the scale up to the rounding of the size); labels (CV_8UC1,
// `unknown` = unknown) are copied.
cv::Mat scale_disparity(const cv::Mat& disparity, cv::Size size);
cv::Mat scale_flow(const cv::Mat& flow, cv::Size size);
cv::Mat scale_labels(const cv::Mat& labels, cv::Size size, unsigned char unknown);
// A mask (CV_8UC1) gathered from the given sources, 0 where a source is -1.
cv::Mat gather_mask(const cv::Mat& mask, const std::vector<int>& sources, cv::Size size);

}  // namespace matchboost::datasets
