#pragma once
// Fine, full-resolution channels read as average features beside the 17 texton
// responses: what the texton bank (smooth filters, σ ≥ 1 px) leaves out and a census
// matcher lives on. A stump on a 1 × 1 rectangle of a census bit tests one term of the
// census Hamming distance; larger rectangles give the share of set bits around the
// pixel; boosting weighs them against the context features.
//
// Channel order (after the 17 texton responses in the average-feature representation):
//   raw CIELab L, a, b (when `lab`), in OpenCV's float units as the texton bank reads
//   them (L in [0, 100], a and b within ±128);
//   then one channel per census bit (kernels_ref/census.hpp, on the 8-bit grey image
//   cv::COLOR_BGR2GRAY gives): 1 where the window pixel at (dx, dy) is darker than the
//   centre, 0 otherwise, in the census's row-major window order, the centre left out.
// Every value lies within ±128, inside the average features' fixed-point bound
// (kTextonResponseBound), and each census bit is exactly 0 or 1, so the fixed-point
// integral images of all of them stay exact.

#include "host/features/descriptor_image.hpp"
#include "kernels_ref/census.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::features {

struct FineChannelParams {
  bool lab = false;  // the three raw CIELab values
  // The census window; 0 x 0 for no census bits, else odd sides with at most 64 bits.
  int census_width = 0;
  int census_height = 0;

  bool has_census() const { return census_width != 0 || census_height != 0; }
  int census_bits() const { return has_census() ? census_width * census_height - 1 : 0; }
  int count() const { return (lab ? 3 : 0) + census_bits(); }
  bool operator==(const FineChannelParams&) const = default;
};

// std::invalid_argument, prefixed with `owner`, for a census window that is neither
// 0 x 0 nor a valid census window (odd sides, at most 64 bits). Inline: the model
// reader checks a model's fine channels without linking the features.
inline void check_fine_channels(const FineChannelParams& params, const std::string& owner) {
  if (!params.has_census()) return;
  try {
    check_census_window({params.census_width, params.census_height});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(owner + ": fine channels' " + e.what() + " (0 x 0: no census bits)");
  }
}

// "lab+census5x5", "lab", "census9x7" or "none": how the tools name a set.
std::string fine_channels_text(const FineChannelParams& params);

// The inverse of fine_channels_text: "none", "lab", "censusWxH", "lab+censusWxH".
// std::invalid_argument naming the text for anything else or an invalid window.
FineChannelParams parse_fine_channels(const std::string& text);

// "L", "a", "b", then "census(dx,dy)" per bit, in channel order.
std::vector<std::string> fine_channel_names(const FineChannelParams& params);

// The fine channels at every pixel of an 8-bit BGR image, params.count() per pixel.
// Throws std::invalid_argument for another image type or invalid parameters.
DescriptorImage fine_channels(const cv::Mat& bgr8, const FineChannelParams& params);

}  // namespace matchboost::features
