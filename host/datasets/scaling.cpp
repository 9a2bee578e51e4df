#include "host/datasets/scaling.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

// The source pixels [first, last] that output pixel `i` of `out` covers along one axis
// of `in` pixels: its footprint is [i, i + 1) * in / out.
void footprint(int i, int in, int out, int& first, int& last) {
  const double ratio = static_cast<double>(in) / out;
  first = std::clamp(static_cast<int>(std::floor(i * ratio)), 0, in - 1);
  last = std::clamp(static_cast<int>(std::ceil((i + 1) * ratio)) - 1, first, in - 1);
}

}  // namespace

cv::Mat finite_mask(const cv::Mat& values) {
  if (values.empty() || values.depth() != CV_32F) throw std::invalid_argument("finite_mask expects a float image");
  cv::Mat known(values.size(), CV_8UC1);
  const int channels = values.channels();
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    for (int x = 0; x < values.cols; ++x) {
      bool finite = true;
      for (int c = 0; c < channels; ++c) finite = finite && std::isfinite(v[x * channels + c]);
      known.at<unsigned char>(y, x) = finite ? 255 : 0;
    }
  }
  return known;
}

namespace {

template <typename T>
cv::Mat gather(const cv::Mat& source, const std::vector<int>& sources, cv::Size size, T missing, T multiplier) {
  cv::Mat out(size, source.type());
  const T* in = source.ptr<T>(0);
  T* o = out.ptr<T>(0);
  for (std::size_t i = 0; i < sources.size(); ++i) o[i] = sources[i] < 0 ? missing : static_cast<T>(in[sources[i]] * multiplier);
  return out;
}

void require(const cv::Mat& m, int type, const char* what) {
  if (m.empty() || m.type() != type || !m.isContinuous())
    throw std::invalid_argument(std::string(what) + " expects a non-empty continuous " + cv::typeToString(type) + " image");
}

}  // namespace

cv::Size scaled_size(cv::Size size, double scale) {
  if (!std::isfinite(scale) || scale <= 0.0)
    throw std::invalid_argument("scale must be finite and positive, got " + std::to_string(scale));
  return {std::max(1, static_cast<int>(std::lround(size.width * scale))),
          std::max(1, static_cast<int>(std::lround(size.height * scale)))};
}

cv::Mat resize_image(const cv::Mat& image, cv::Size size) {
  if (image.size() == size) return image.clone();
  const bool shrinking = size.width < image.cols || size.height < image.rows;
  cv::Mat out;
  cv::resize(image, out, size, 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

std::vector<int> nearest_known_sources(const cv::Mat& known, cv::Size size) {
  require(known, CV_8UC1, "nearest_known_sources");
  const double rx = static_cast<double>(known.cols) / size.width, ry = static_cast<double>(known.rows) / size.height;
  std::vector<int> sources(static_cast<std::size_t>(size.area()), -1);
  for (int y = 0; y < size.height; ++y) {
    int y0 = 0, y1 = 0;
    footprint(y, known.rows, size.height, y0, y1);
    const double cy = (y + 0.5) * ry;
    for (int x = 0; x < size.width; ++x) {
      int x0 = 0, x1 = 0;
      footprint(x, known.cols, size.width, x0, x1);
      const double cx = (x + 0.5) * rx;
      double best = std::numeric_limits<double>::infinity();
      int& chosen = sources[static_cast<std::size_t>(y * size.width + x)];
      for (int sy = y0; sy <= y1; ++sy)
        for (int sx = x0; sx <= x1; ++sx) {
          if (known.at<unsigned char>(sy, sx) == 0) continue;
          const double dx = sx + 0.5 - cx, dy = sy + 0.5 - cy, distance = dx * dx + dy * dy;
          if (distance < best) {
            best = distance;
            chosen = sy * known.cols + sx;
          }
        }
    }
  }
  return sources;
}

cv::Mat scale_disparity(const cv::Mat& disparity, cv::Size size) {
  require(disparity, CV_32FC1, "scale_disparity");
  const auto sources = nearest_known_sources(finite_mask(disparity), size);
  return gather<float>(disparity, sources, size, std::numeric_limits<float>::quiet_NaN(),
                       static_cast<float>(static_cast<double>(size.width) / disparity.cols));
}

cv::Mat scale_flow(const cv::Mat& flow, cv::Size size) {
  require(flow, CV_32FC2, "scale_flow");
  const auto sources = nearest_known_sources(finite_mask(flow), size);
  const cv::Vec2f ratio(static_cast<float>(static_cast<double>(size.width) / flow.cols),
                        static_cast<float>(static_cast<double>(size.height) / flow.rows));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(size, CV_32FC2);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const cv::Vec2f v = sources[i] < 0 ? cv::Vec2f(nan, nan) : flow.ptr<cv::Vec2f>(0)[sources[i]];
    out.ptr<cv::Vec2f>(0)[i] = cv::Vec2f(v[0] * ratio[0], v[1] * ratio[1]);
  }
  return out;
}

cv::Mat scale_labels(const cv::Mat& labels, cv::Size size, unsigned char unknown) {
  require(labels, CV_8UC1, "scale_labels");
  const auto sources = nearest_known_sources(labels != unknown, size);
  return gather<unsigned char>(labels, sources, size, unknown, 1);
}

cv::Mat gather_mask(const cv::Mat& mask, const std::vector<int>& sources, cv::Size size) {
  require(mask, CV_8UC1, "gather_mask");
  if (sources.size() != static_cast<std::size_t>(size.area())) throw std::invalid_argument("gather_mask: sources do not match the size");
  return gather<unsigned char>(mask, sources, size, 0, 1);
}

}  // namespace matchboost::datasets
