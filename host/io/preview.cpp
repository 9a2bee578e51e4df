#include "host/io/preview.hpp"

#include "host/io/flo.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace matchboost::io {
namespace {

// RGB colours in [0, 1] around the wheel, starting at red, each segment ramping one
// primary up or down while the others stay fixed.
struct ColourWheel {
  static constexpr std::array<int, 6> kSegments = {15, 6, 4, 11, 13, 6};  // RY, YG, GC, CB, BM, MR
  static constexpr int kColours = 15 + 6 + 4 + 11 + 13 + 6;

  ColourWheel() {
    // Per segment: which channel ramps (R = 0, G = 1, B = 2), whether up or down, and
    // the colour at the segment's start.
    struct Ramp {
      int channel;
      bool up;
      std::array<float, 3> start;
    };
    const std::array<Ramp, 6> ramps = {{
        {1, true, {1, 0, 0}},   // red -> yellow: G rises
        {0, false, {1, 1, 0}},  // yellow -> green: R falls
        {2, true, {0, 1, 0}},   // green -> cyan: B rises
        {1, false, {0, 1, 1}},  // cyan -> blue: G falls
        {0, true, {0, 0, 1}},   // blue -> magenta: R rises
        {2, false, {1, 0, 1}},  // magenta -> red: B falls
    }};
    int at = 0;
    for (std::size_t s = 0; s < ramps.size(); ++s) {
      for (int i = 0; i < kSegments[s]; ++i, ++at) {
        std::array<float, 3> rgb = ramps[s].start;
        const float t = static_cast<float>(i) / static_cast<float>(kSegments[s]);
        rgb[static_cast<std::size_t>(ramps[s].channel)] = ramps[s].up ? t : 1.0f - t;
        colours[static_cast<std::size_t>(at)] = rgb;
      }
    }
  }

  std::array<std::array<float, 3>, kColours> colours{};
};

const ColourWheel& wheel() {
  static const ColourWheel instance;
  return instance;
}

cv::Vec3b flow_colour(float u, float v) {  // u, v already divided by the maximum magnitude
  const auto& colours = wheel().colours;
  const float radius = std::hypot(u, v);
  // The wheel starts (and ends) at +u: right is red, down (+v, image rows grow
  // downwards) orange, left cyan, up blue-violet.
  const float angle = std::atan2(-v, -u) / std::numbers::pi_v<float>;  // [-1, 1]
  const float position = (angle + 1.0f) / 2.0f * static_cast<float>(ColourWheel::kColours - 1);
  const int k0 = static_cast<int>(std::floor(position));
  const int k1 = (k0 + 1) % ColourWheel::kColours;
  const float f = position - static_cast<float>(k0);
  cv::Vec3b bgr;
  for (std::size_t c = 0; c < 3; ++c) {
    float value = (1.0f - f) * colours[static_cast<std::size_t>(k0)][c] + f * colours[static_cast<std::size_t>(k1)][c];
    value = radius <= 1.0f ? 1.0f - radius * (1.0f - value) : value * 0.75f;
    bgr[static_cast<int>(2 - c)] = static_cast<unsigned char>(std::lround(255.0f * value));
  }
  return bgr;
}

}  // namespace

cv::Mat colourise_disparity(const cv::Mat& disparity_f32, float min_d, float max_d) {
  if (disparity_f32.empty() || disparity_f32.type() != CV_32FC1)
    throw std::invalid_argument("colourise_disparity expects a non-empty CV_32FC1 image, got " +
                                cv::typeToString(disparity_f32.type()));
  if (!std::isfinite(min_d) || !std::isfinite(max_d) || !(min_d < max_d))
    throw std::invalid_argument("colourise_disparity: range [" + std::to_string(min_d) + ", " + std::to_string(max_d) +
                                "] is not a finite range with min < max");
  cv::Mat levels(disparity_f32.size(), CV_8UC1);
  const float scale = 255.0f / (max_d - min_d);
  for (int y = 0; y < disparity_f32.rows; ++y) {
    const float* in = disparity_f32.ptr<float>(y);
    auto* out = levels.ptr<unsigned char>(y);
    for (int x = 0; x < disparity_f32.cols; ++x) {
      const float t = std::isfinite(in[x]) ? std::clamp((in[x] - min_d) * scale, 0.0f, 255.0f) : 0.0f;
      out[x] = static_cast<unsigned char>(std::lround(t));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(levels, colour, cv::COLORMAP_TURBO);
  for (int y = 0; y < disparity_f32.rows; ++y) {
    const float* in = disparity_f32.ptr<float>(y);
    auto* out = colour.ptr<cv::Vec3b>(y);
    for (int x = 0; x < disparity_f32.cols; ++x)
      if (!std::isfinite(in[x])) out[x] = cv::Vec3b(0, 0, 0);
  }
  return colour;
}

cv::Mat colourise_flow(const cv::Mat& flow_f32c2, float max_magnitude) {
  if (flow_f32c2.empty() || flow_f32c2.type() != CV_32FC2)
    throw std::invalid_argument("colourise_flow expects a non-empty CV_32FC2 (u, v) image, got " +
                                cv::typeToString(flow_f32c2.type()));
  if (!std::isfinite(max_magnitude) || !(max_magnitude > 0.0f))
    throw std::invalid_argument("colourise_flow: max_magnitude " + std::to_string(max_magnitude) +
                                " is not a positive number");
  cv::Mat colour(flow_f32c2.size(), CV_8UC3);
  for (int y = 0; y < flow_f32c2.rows; ++y) {
    const auto* in = flow_f32c2.ptr<cv::Vec2f>(y);
    auto* out = colour.ptr<cv::Vec3b>(y);
    for (int x = 0; x < flow_f32c2.cols; ++x) {
      const float u = in[x][0];
      const float v = in[x][1];
      const bool known = std::isfinite(u) && std::isfinite(v) && std::abs(u) <= kFloUnknownAbove &&
                         std::abs(v) <= kFloUnknownAbove;
      out[x] = known ? flow_colour(u / max_magnitude, v / max_magnitude) : cv::Vec3b(0, 0, 0);
    }
  }
  return colour;
}

cv::Mat overlay_change(const cv::Mat& after_bgr, const cv::Mat& change_probability) {
  if (after_bgr.type() != CV_8UC3 || change_probability.type() != CV_32FC1 || after_bgr.size() != change_probability.size())
    throw std::invalid_argument("overlay_change: needs a CV_8UC3 image and a CV_32FC1 probability of its size");
  cv::Mat grey, out;
  cv::cvtColor(after_bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  for (int y = 0; y < out.rows; ++y) {
    const float* p = change_probability.ptr<float>(y);
    cv::Vec3b* q = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x)
      if (p[x] > 0.5f) q[x] = {static_cast<std::uint8_t>(q[x][0] / 2), static_cast<std::uint8_t>(q[x][1] / 2),
                               static_cast<std::uint8_t>(q[x][2] / 2 + 128)};
  }
  return out;
}

}  // namespace matchboost::io
