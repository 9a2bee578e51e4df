#include "host/features/fine_channels.hpp"

#include "host/features/input_check.hpp"
#include "host/features/texton.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <cstdio>
#include <span>
#include <stdexcept>

namespace matchboost::features {

std::string fine_channels_text(const FineChannelParams& params) {
  std::string text = params.lab ? "lab" : "";
  if (params.has_census())
    text += (text.empty() ? "census" : "+census") + std::to_string(params.census_width) + "x" +
            std::to_string(params.census_height);
  return text.empty() ? "none" : text;
}

FineChannelParams parse_fine_channels(const std::string& text) {
  FineChannelParams params;
  if (text == "none") return params;
  const auto bad = [&] {
    return std::invalid_argument("fine channels '" + text + "': expected none, lab, censusWxH or lab+censusWxH");
  };
  std::string rest = text;
  if (rest.rfind("lab", 0) == 0) {
    params.lab = true;
    rest.erase(0, 3);
    if (rest.empty()) return params;
    if (rest[0] != '+') throw bad();
    rest.erase(0, 1);
  }
  int width = 0, height = 0, used = 0;
  if (std::sscanf(rest.c_str(), "census%dx%d%n", &width, &height, &used) != 2 ||
      used != static_cast<int>(rest.size()) || width < 1 || height < 1)
    throw bad();
  params.census_width = width;
  params.census_height = height;
  check_fine_channels(params, "fine channels '" + text + "'");
  return params;
}

std::vector<std::string> fine_channel_names(const FineChannelParams& params) {
  std::vector<std::string> names;
  if (params.lab) names = {"L", "a", "b"};
  const int rx = params.census_width / 2, ry = params.census_height / 2;
  if (params.has_census())
    for (int dy = -ry; dy <= ry; ++dy)
      for (int dx = -rx; dx <= rx; ++dx)
        if (dx != 0 || dy != 0) names.push_back("census(" + std::to_string(dx) + "," + std::to_string(dy) + ")");
  return names;
}

DescriptorImage fine_channels(const cv::Mat& bgr8, const FineChannelParams& params) {
  require_bgr8(bgr8, "fine_channels");
  check_fine_channels(params, "fine_channels");
  DescriptorImage out(bgr8.cols, bgr8.rows, params.count());
  int next = 0;
  if (params.lab) {
    const cv::Mat lab = cielab(bgr8);
    for (int y = 0; y < lab.rows; ++y) {
      const cv::Vec3f* row = lab.ptr<cv::Vec3f>(y);
      for (int x = 0; x < lab.cols; ++x)
        for (int c = 0; c < 3; ++c) out.at(x, y)[c] = row[x][c];
    }
    next = 3;
  }
  if (params.has_census()) {
    cv::Mat grey;
    cv::cvtColor(bgr8, grey, cv::COLOR_BGR2GRAY);
    const std::vector<std::uint64_t> census =
        census_transform(std::span<const std::uint8_t>(grey.data, grey.total()), grey.cols, grey.rows,
                         {params.census_width, params.census_height});
    const int bits = params.census_bits();
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) {
        const std::uint64_t word = census[static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) +
                                          static_cast<std::size_t>(x)];
        float* channel = out.at(x, y) + next;
        for (int b = 0; b < bits; ++b) channel[b] = static_cast<float>((word >> b) & 1u);
      }
  }
  return out;
}

}  // namespace matchboost::features
