#include "host/evaluation/hole_filling.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace matchboost::evaluation {

namespace {

// One line of pixels (a row, or a column with `stride` = the row length) filled in place;
// with `interior` false only the runs touching its ends are filled.
void fill_line(float* p, int length, std::ptrdiff_t stride, bool interior) {
  auto at = [&](int i) -> float& { return p[i * stride]; };
  int first = -1, last = -1;
  for (int i = 0; i < length; ++i)
    if (std::isfinite(at(i))) {
      if (first < 0) first = i;
      last = i;
    }
  if (first < 0) return;  // nothing valid in this line
  if (interior) {
    for (int i = first + 1; i < last;) {
      if (std::isfinite(at(i))) {
        ++i;
        continue;
      }
      int end = i;
      while (!std::isfinite(at(end))) ++end;  // ends at a valid pixel: last is valid
      const float fill = std::min(at(i - 1), at(end));
      for (int j = i; j < end; ++j) at(j) = fill;
      i = end;
    }
  }
  for (int i = 0; i < first; ++i) at(i) = at(first);
  for (int i = last + 1; i < length; ++i) at(i) = at(last);
}

}  // namespace

cv::Mat fill_disparity_holes(const cv::Mat& disparity) {
  if (disparity.empty() || disparity.type() != CV_32FC1)
    throw std::invalid_argument("fill_disparity_holes expects a non-empty CV_32FC1 disparity map");
  cv::Mat out = disparity.clone();  // continuous
  float* data = out.ptr<float>(0);
  for (int y = 0; y < out.rows; ++y) fill_line(data + static_cast<std::ptrdiff_t>(y) * out.cols, out.cols, 1, true);
  for (int x = 0; x < out.cols; ++x) fill_line(data + x, out.rows, out.cols, false);
  // What the devkit leaves invalid (rows without a valid pixel between valid rows, a map
  // without any) becomes 0.
  out.forEach<float>([](float& d, const int*) {
    if (!std::isfinite(d)) d = 0.0f;
  });
  return out;
}

}  // namespace matchboost::evaluation
