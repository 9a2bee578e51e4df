#pragma once
// Colour pictures of disparity maps, flow fields and change maps for people to look at
// (not for reading back: use pfm.hpp, kitti_png.hpp, flo.hpp or npy.hpp for data). All
// return CV_8UC3 in OpenCV's B, G, R order, ready for write_png (image_file.hpp).

#include "host/io/image_file.hpp"

#include <opencv2/core.hpp>

namespace matchboost::io {

// Maps a CV_32FC1 disparity map through the Turbo colormap (cv::COLORMAP_TURBO):
// min_d and below dark blue, max_d and above dark red. Non-finite pixels (NaN, the
// readers' invalid marker, and +-inf) are black. Requires min_d < max_d, both finite.
cv::Mat colourise_disparity(const cv::Mat& disparity_f32, float min_d, float max_d);

// The Middlebury flow colour coding (Baker et al. 2011): hue from the direction on a
// 55-colour wheel (red, yellow, green, cyan, blue, magenta segments of 15, 6, 4, 11,
// 13, 6 colours), saturation from the magnitude relative to max_magnitude (white at
// zero flow, the full hue at max_magnitude; longer vectors are clamped to the full hue
// and darkened to 75 %). Pixels with a NaN component or one above 1e9 in magnitude
// (Middlebury's unknown) are black. `flow_f32c2` is CV_32FC2 (u, v); max_magnitude > 0.
cv::Mat colourise_flow(const cv::Mat& flow_f32c2, float max_magnitude);

// A change map over the image it happened in: `after_bgr` (CV_8UC3) in grey, and where
// `change_probability` (CV_32FC1 of its size) is above 0.5, half that grey and half pure
// red, so the changed areas read at a glance in their context. std::invalid_argument for
// types or sizes that disagree.
cv::Mat overlay_change(const cv::Mat& after_bgr, const cv::Mat& change_probability);

}  // namespace matchboost::io
