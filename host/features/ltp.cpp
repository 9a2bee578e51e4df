#include "host/features/ltp.hpp"

#include "host/features/input_check.hpp"
#include "util/parallel.hpp"

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace matchboost::features {
namespace {

// Bilinear weights are integers with kWeightBits fractional bits per axis, so a tap
// weight is a multiple of 2^-24 and the four weights of a neighbour sum to exactly
// 2^24. Interpolated values are then exact integers (in units of 2^-24 grey levels),
// and the threshold tests are exact and shift exactly with a brightness offset.
// Quantising the weights to 1/4096 moves an interpolated value by well under 0.1 grey
// levels, which is far below tau.
constexpr int kWeightBits = 12;
constexpr std::int64_t kAxisOne = std::int64_t{1} << kWeightBits;
constexpr std::int64_t kOne = kAxisOne * kAxisOne;

// Radius 2 neighbours plus the extra bilinear tap to their right/below.
constexpr int kPad = 3;

struct Neighbour {
  int dx0, dy0;                  // top-left of the 2x2 taps, relative to the centre
  std::array<std::int64_t, 4> w;  // weights of (dx0,dy0), (dx0+1,dy0), (dx0,dy0+1), (dx0+1,dy0+1)
};

// cos/sin of multiples of pi/4 are not exactly 0 or +-1 in floating point; snap them
// so that the axis neighbours are single pixels with weight exactly one.
double snapped(double v) {
  const double r = std::round(v);
  return std::abs(v - r) < 1e-9 ? r : v;
}

std::array<Neighbour, kLtpNeighbours> sampling_geometry() {
  std::array<Neighbour, kLtpNeighbours> geometry{};
  for (int ring = 0; ring < kLtpRings; ++ring) {
    const double radius = ring + 1;
    for (int k = 0; k < kLtpNeighboursPerRing; ++k) {
      const double angle = k * std::numbers::pi / 4.0;
      const double x = snapped(radius * std::cos(angle)), y = snapped(radius * std::sin(angle));
      const double fx = x - std::floor(x), fy = y - std::floor(y);
      const auto wx1 = static_cast<std::int64_t>(std::lround(fx * static_cast<double>(kAxisOne)));
      const auto wy1 = static_cast<std::int64_t>(std::lround(fy * static_cast<double>(kAxisOne)));
      const std::int64_t wx0 = kAxisOne - wx1, wy0 = kAxisOne - wy1;
      geometry[static_cast<std::size_t>(ring * kLtpNeighboursPerRing + k)] = {
          static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)), {wx0 * wy0, wx1 * wy0, wx0 * wy1, wx1 * wy1}};
    }
  }
  return geometry;
}

void validate(const cv::Mat& bgr8, const LtpParams& params) {
  require_bgr8(bgr8, "ltp_codes");
  if (!(params.tau > 0.0) || !std::isfinite(params.tau))
    throw std::invalid_argument("ltp_codes: tau must be a finite number > 0, got " + std::to_string(params.tau));
}

}  // namespace

DescriptorImage ltp_codes(const cv::Mat& bgr8, const LtpParams& params) {
  validate(bgr8, params);
  static const std::array<Neighbour, kLtpNeighbours> geometry = sampling_geometry();

  cv::Mat grey, padded;
  cv::cvtColor(bgr8, grey, cv::COLOR_BGR2GRAY);
  cv::copyMakeBorder(grey, padded, kPad, kPad, kPad, kPad, cv::BORDER_REPLICATE);

  // The threshold in the same fixed-point units as the interpolated values.
  const double tau_fixed = params.tau * static_cast<double>(kOne);
  DescriptorImage codes(bgr8.cols, bgr8.rows, kLtpDims);
  parallel_for(0, bgr8.rows, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    auto pixel = [&](int px, int py) -> std::int64_t { return padded.at<std::uint8_t>(py + kPad, px + kPad); };
    for (int x = 0; x < bgr8.cols; ++x) {
      const std::int64_t centre = pixel(x, y) * kOne;
      float* out = codes.at(x, y);
      for (int n = 0; n < kLtpNeighbours; ++n) {
        const Neighbour& nb = geometry[static_cast<std::size_t>(n)];
        const int x0 = x + nb.dx0, y0 = y + nb.dy0;
        const std::int64_t value = nb.w[0] * pixel(x0, y0) + nb.w[1] * pixel(x0 + 1, y0) +
                                   nb.w[2] * pixel(x0, y0 + 1) + nb.w[3] * pixel(x0 + 1, y0 + 1);
        const auto difference = static_cast<double>(value - centre);  // exact: |difference| < 2^32
        out[n] = difference >= tau_fixed ? 1.0f : 0.0f;
        out[kLtpNeighbours + n] = difference <= -tau_fixed ? 1.0f : 0.0f;
      }
    }
  });
  return codes;
}

}  // namespace matchboost::features
