#pragma once
// The census transform (Zabih & Woodfill 1994) and its Hamming-distance matching cost,
// the hand-designed cost that semi-global matching is measured with (libSGM's recipe).
//
// census(x, y) has one bit per pixel q of the window around (x, y), the centre left out,
// set when I(q) < I(x, y); pixels beyond the border take the nearest border pixel's
// value. Bits are in row-major window order, the first window pixel in the lowest bit.
// The cost of a left pixel x against right pixel x - d is the number of bits in which
// their census differ, 0 .. window_width * window_height - 1; a candidate outside the
// right image costs kCensusOutside (above every Hamming distance).
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace matchboost {

struct CensusWindow {
  int width = 9, height = 7;  // odd, and width * height - 1 <= 64 bits
  int bits() const { return width * height - 1; }
};

inline constexpr std::uint8_t kCensusOutside = 255;

// std::invalid_argument for a window that is even or exceeds 64 bits (every
// implementation checks this first; inline so that the model reader, which checks a
// model's census window, needs no kernel).
inline void check_census_window(const CensusWindow& window) {
  if (window.width < 1 || window.height < 1 || window.width % 2 == 0 || window.height % 2 == 0 || window.bits() > 64)
    throw std::invalid_argument("census: the window must be odd in both sides and hold at most 65 pixels");
}

// `grey`: width x height intensities, row-major. std::invalid_argument for a window that
// is even or exceeds 64 bits.
std::vector<std::uint64_t> census_transform(std::span<const std::uint8_t> grey, int width, int height,
                                            const CensusWindow& window);

// cost[(y * width + x) * disparities + k] for d = d_min + k: the Hamming distance of
// left census (x, y) and right census (x - d, y), or kCensusOutside where x - d leaves
// the image.
std::vector<std::uint8_t> census_cost_volume(std::span<const std::uint64_t> left, std::span<const std::uint64_t> right,
                                             int width, int height, int d_min, int disparities);

}  // namespace matchboost
