#include "host/features/texton.hpp"

#include "host/features/input_check.hpp"
#include "util/parallel.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::features {
namespace {

std::string sigma_text(float sigma) { return std::to_string(sigma); }

void check_sigma(float sigma, const char* what) {
  if (!(std::isfinite(sigma) && sigma > 0.0f))
    throw std::invalid_argument(std::string("texton_responses: ") + what + " sigma must be positive and finite, got " +
                                sigma_text(sigma));
  if (sigma < kTextonMinSigma)
    throw std::invalid_argument(std::string("texton_responses: ") + what + " sigma " + sigma_text(sigma) +
                                " px is below the minimum " + sigma_text(kTextonMinSigma) +
                                " px (the sampled kernels degenerate; see kTextonMinSigma)");
}

// Throws unless a kernel's normalising sum or moment is finite and non-zero: the last line
// of defence against a σ (or truncation) for which the sampled Gaussian collapses onto its
// centre tap and the division would fill every response with NaN or infinity.
void check_normaliser(double value, const char* what, float sigma) {
  if (!(std::isfinite(value) && value != 0.0))
    throw std::invalid_argument("texton_responses: sigma " + sigma_text(sigma) + " gives a degenerate kernel (" + what +
                                " = " + std::to_string(value) + ")");
}

void check_params(const TextonParams& p) {
  for (float s : p.gaussian_sigmas) check_sigma(s, "Gaussian");
  for (float s : p.log_sigmas) check_sigma(s, "LoG");
  for (float s : p.derivative_sigmas) check_sigma(s, "derivative");
  if (!(std::isfinite(p.radius_in_sigmas) && p.radius_in_sigmas > 0.0f))
    throw std::invalid_argument("texton_responses: radius_in_sigmas must be positive and finite");
  if (p.border_type != cv::BORDER_REFLECT && p.border_type != cv::BORDER_REFLECT_101 &&
      p.border_type != cv::BORDER_REPLICATE)
    throw std::invalid_argument(
        "texton_responses: border_type must be BORDER_REFLECT, BORDER_REFLECT_101 or BORDER_REPLICATE, got " +
        std::to_string(p.border_type));
}

// Writes channel c of `response` (a strip starting at image row y0) into dimension d.
void store(const cv::Mat& response, int channel, int y0, int d, DescriptorImage& out) {
  const int channels = response.channels();
  for (int r = 0; r < response.rows; ++r) {
    const float* src = response.ptr<float>(r) + channel;
    float* dst = out.at(0, y0 + r) + d;
    for (int x = 0; x < response.cols; ++x) dst[static_cast<std::size_t>(x) * kTextonDims] = src[x * channels];
  }
}

// OpenCV 4.6 builds the lookup tables of cvtColor(..., COLOR_BGR2Lab) on first use
// behind an unsynchronised `static bool initialized` (imgproc/src/color_lab.cpp,
// initLabTabs; fixed in OpenCV 4.9 by opencv/opencv#24581). Threads that make their
// first Lab conversion at the same time (batch preparation threads, one image each) race:
// each builds its own copy of the tables, overwriting the shared pointers, and every copy
// but the last is lost (4.7 MB each, reported by LeakSanitizer as a leak from
// cv::fastMalloc). A function-local static is initialised exactly once while any other
// caller waits ([stmt.dcl]/4), so the first conversion always runs alone.
void build_opencv_lab_tables_once() {
  static const bool built = [] {
    const cv::Mat pixel(1, 1, CV_32FC3, cv::Scalar::all(0.5));
    cv::Mat lab;
    cv::cvtColor(pixel, lab, cv::COLOR_BGR2Lab);
    return true;
  }();
  static_cast<void>(built);
}

}  // namespace

cv::Mat cielab(const cv::Mat& bgr8) {
  require_bgr8(bgr8, "cielab");
  cv::Mat bgr_unit, lab;
  bgr8.convertTo(bgr_unit, CV_32F, 1.0 / 255.0);  // float Lab conversion expects [0, 1]
  build_opencv_lab_tables_once();
  cv::cvtColor(bgr_unit, lab, cv::COLOR_BGR2Lab);
  return lab;
}

TextonKernels texton_kernels(float sigma, float radius_in_sigmas) {
  check_sigma(sigma, "kernel");
  if (!(std::isfinite(radius_in_sigmas) && radius_in_sigmas > 0.0f))
    throw std::invalid_argument("texton_responses: radius_in_sigmas must be positive and finite");
  const int radius = std::max(1, static_cast<int>(std::ceil(static_cast<double>(radius_in_sigmas * sigma))));
  const int taps = 2 * radius + 1;
  const double s2 = static_cast<double>(sigma) * static_cast<double>(sigma);
  std::vector<double> g(static_cast<std::size_t>(taps)), d1(g.size()), d2(g.size());
  for (int k = -radius; k <= radius; ++k) g[static_cast<std::size_t>(k + radius)] = std::exp(-0.5 * k * k / s2);
  double g_sum = 0.0, d1_moment = 0.0, d2_sum = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    const auto i = static_cast<std::size_t>(k + radius);
    g_sum += g[i];
    d1[i] = k * g[i];  // ∝ -g'(k), flipped for correlation
    d1_moment += k * d1[i];
    d2[i] = (k * k / s2 - 1.0) * g[i];  // ∝ g''(k), symmetric
    d2_sum += d2[i];
  }
  // Truncation leaves the sampled g'' a small DC term; remove it in the shape of g so the
  // kernel stays smooth and a constant image gives zero.
  double d2_moment = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    const auto i = static_cast<std::size_t>(k + radius);
    d2[i] -= d2_sum / g_sum * g[i];
    d2_moment += static_cast<double>(k) * k * d2[i];
  }
  check_normaliser(g_sum, "Gaussian sum", sigma);
  check_normaliser(d1_moment, "first-derivative moment", sigma);
  check_normaliser(d2_moment, "second-derivative moment", sigma);
  TextonKernels set{cv::Mat(taps, 1, CV_32F), cv::Mat(taps, 1, CV_32F), cv::Mat(taps, 1, CV_32F)};
  for (int i = 0; i < taps; ++i) {
    const auto u = static_cast<std::size_t>(i);
    set.gauss.at<float>(i) = static_cast<float>(g[u] / g_sum);
    set.first.at<float>(i) = static_cast<float>(d1[u] / d1_moment);
    set.second.at<float>(i) = static_cast<float>(2.0 * d2[u] / d2_moment);
  }
  return set;
}

DescriptorImage texton_responses(const cv::Mat& bgr8, const TextonParams& params) {
  require_bgr8(bgr8, "texton_responses");
  check_params(params);

  const cv::Mat lab = cielab(bgr8);
  cv::Mat lightness;
  cv::extractChannel(lab, lightness, 0);

  std::array<TextonKernels, 3> gauss;
  std::array<TextonKernels, 4> log;
  std::array<TextonKernels, 2> deriv;
  for (std::size_t i = 0; i < gauss.size(); ++i)
    gauss[i] = texton_kernels(params.gaussian_sigmas[i], params.radius_in_sigmas);
  for (std::size_t i = 0; i < log.size(); ++i) log[i] = texton_kernels(params.log_sigmas[i], params.radius_in_sigmas);
  for (std::size_t i = 0; i < deriv.size(); ++i)
    deriv[i] = texton_kernels(params.derivative_sigmas[i], params.radius_in_sigmas);

  DescriptorImage out(bgr8.cols, bgr8.rows, kTextonDims);
  // Horizontal strips in parallel. A strip is a ROI of the whole image, and OpenCV's
  // filters read the rows above and below a ROI from its parent, so the result is the
  // same as filtering the whole image at once (the border rule applies only at the
  // image's own edges). Several strips per worker even out the load.
  const int strips = std::min(bgr8.rows, 4 * static_cast<int>(worker_count()));
  const int border = params.border_type;
  parallel_for(0, strips, [&](std::ptrdiff_t s) {
    const int y0 = static_cast<int>(bgr8.rows * s / strips), y1 = static_cast<int>(bgr8.rows * (s + 1) / strips);
    if (y0 == y1) return;
    const cv::Mat lab_strip = lab.rowRange(y0, y1), l_strip = lightness.rowRange(y0, y1);
    const cv::Point anchor(-1, -1);
    cv::Mat a, b;
    int d = 0;
    for (const TextonKernels& k : gauss) {  // d 0..8: L, a, b at each σ
      cv::sepFilter2D(lab_strip, a, CV_32F, k.gauss, k.gauss, anchor, 0.0, border);
      for (int c = 0; c < 3; ++c) store(a, c, y0, d++, out);
    }
    for (const TextonKernels& k : log) {  // d 9..12: d²/dx² + d²/dy²
      cv::sepFilter2D(l_strip, a, CV_32F, k.second, k.gauss, anchor, 0.0, border);
      cv::sepFilter2D(l_strip, b, CV_32F, k.gauss, k.second, anchor, 0.0, border);
      a += b;
      store(a, 0, y0, d++, out);
    }
    for (const TextonKernels& k : deriv) {  // d 13..16: d/dx, d/dy (y down)
      cv::sepFilter2D(l_strip, a, CV_32F, k.first, k.gauss, anchor, 0.0, border);
      store(a, 0, y0, d++, out);
      cv::sepFilter2D(l_strip, a, CV_32F, k.gauss, k.first, anchor, 0.0, border);
      store(a, 0, y0, d++, out);
    }
  });
  return out;
}

}  // namespace matchboost::features
