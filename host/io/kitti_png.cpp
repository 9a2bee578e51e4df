#include "host/io/kitti_png.hpp"

#include "host/io/mat_check.hpp"
#include "host/io/image_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace matchboost::io {
namespace {

constexpr float kDisparityScale = 256.0f;
constexpr float kFlowScale = 64.0f;
constexpr float kFlowOffset = 32768.0f;  // 2^15

std::string pixel(int x, int y) {
  // Built by appending: GCC 12 misreports `"(" + std::string` as an overlapping memcpy.
  std::string text = "x ";
  text += std::to_string(x) + ", y " + std::to_string(y);
  return text;
}

std::uint16_t flow_component(float f) {
  const float stored = std::round(f * kFlowScale + kFlowOffset);
  return static_cast<std::uint16_t>(std::clamp(stored, 0.0f, 65535.0f));
}

}  // namespace

void write_kitti_disparity(const std::string& path, const cv::Mat& disparity) {
  require_type(disparity, CV_32FC1, path, "write_kitti_disparity");
  cv::Mat stored(disparity.size(), CV_16UC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* in = disparity.ptr<float>(y);
    auto* out = stored.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const float d = in[x];
      if (std::isnan(d) || d <= 0.0f) {
        out[x] = 0;
      } else if (d > kKittiMaxDisparity) {
        throw std::invalid_argument(path + ": disparity " + std::to_string(d) + " at " + pixel(x, y) +
                                    " exceeds the KITTI PNG maximum of 65535/256 = 255.996");
      } else {
        out[x] = static_cast<std::uint16_t>(std::max(1.0f, std::round(d * kDisparityScale)));
      }
    }
  }
  write_png(path, stored);
}

cv::Mat read_kitti_disparity(const std::string& path) {
  const cv::Mat stored = read_image_unchanged(path);
  if (stored.type() != CV_16UC1)
    throw std::runtime_error(path + ": not a KITTI disparity PNG: expected 16-bit single-channel, got " +
                             cv::typeToString(stored.type()));
  cv::Mat disparity(stored.size(), CV_32FC1);
  for (int y = 0; y < stored.rows; ++y) {
    const auto* in = stored.ptr<std::uint16_t>(y);
    float* out = disparity.ptr<float>(y);
    for (int x = 0; x < stored.cols; ++x)
      out[x] = in[x] == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(in[x]) / kDisparityScale;
  }
  return disparity;
}

void write_kitti_flow(const std::string& path, const cv::Mat& flow) {
  require_type(flow, CV_32FC2, path, "write_kitti_flow");
  cv::Mat stored(flow.size(), CV_16UC3);  // B, G, R as OpenCV orders them
  for (int y = 0; y < flow.rows; ++y) {
    const auto* in = flow.ptr<cv::Vec2f>(y);
    auto* out = stored.ptr<cv::Vec3w>(y);
    for (int x = 0; x < flow.cols; ++x) {
      const float u = in[x][0];
      const float v = in[x][1];
      if (std::isnan(u) || std::isnan(v))
        out[x] = cv::Vec3w(0, 0, 0);
      else
        out[x] = cv::Vec3w(1, flow_component(v), flow_component(u));
    }
  }
  write_png(path, stored);
}

cv::Mat read_kitti_flow(const std::string& path) {
  const cv::Mat stored = read_image_unchanged(path);
  if (stored.type() != CV_16UC3)
    throw std::runtime_error(path + ": not a KITTI flow PNG: expected 16-bit 3-channel, got " +
                             cv::typeToString(stored.type()));
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat flow(stored.size(), CV_32FC2);
  for (int y = 0; y < stored.rows; ++y) {
    const auto* in = stored.ptr<cv::Vec3w>(y);
    auto* out = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < stored.cols; ++x) {
      const cv::Vec3w bgr = in[x];
      out[x] = bgr[0] == 0 ? cv::Vec2f(nan, nan)
                           : cv::Vec2f((static_cast<float>(bgr[2]) - kFlowOffset) / kFlowScale,
                                       (static_cast<float>(bgr[1]) - kFlowOffset) / kFlowScale);
    }
  }
  return flow;
}

}  // namespace matchboost::io
