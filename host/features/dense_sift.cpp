#include "host/features/dense_sift.hpp"

#include "host/features/input_check.hpp"
#include "util/parallel.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <future>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::features {
namespace {

constexpr int kO = kSiftOrientations;

// A row-major grid of 8-bin orientation histograms, one per position, zero-initialised.
struct OrientationGrid {
  int width = 0, height = 0;
  std::vector<float> bins;
  OrientationGrid(int w, int h)
      : width(w), height(h), bins(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * kO, 0.0f) {}
  float* row(int y) { return bins.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width) * kO; }
  const float* row(int y) const { return const_cast<OrientationGrid*>(this)->row(y); }
};

void check_input(const cv::Mat& bgr8, const DenseSiftParams& p) {
  require_bgr8(bgr8, "dense_sift");
  if (p.cell_size < 1 || p.cell_size > 256)
    throw std::invalid_argument("dense_sift: cell_size must be in [1, 256] px, got " + std::to_string(p.cell_size));
  if (!(std::isfinite(p.magnification) && p.magnification >= 0.0f))
    throw std::invalid_argument("dense_sift: magnification must be >= 0 and finite");
  if (!(std::isfinite(p.min_norm) && p.min_norm >= 0.0f))
    throw std::invalid_argument("dense_sift: min_norm must be >= 0 and finite");
  if (!(std::isfinite(p.clip) && p.clip > 0.0f)) throw std::invalid_argument("dense_sift: clip must be > 0 and finite");
}

// Grey in [0, 1], smoothed to the descriptor's scale (see DenseSiftParams::magnification).
cv::Mat smoothed_grey(const cv::Mat& bgr8, const DenseSiftParams& p) {
  cv::Mat bgr_unit, grey;
  bgr8.convertTo(bgr_unit, CV_32F, 1.0 / 255.0);  // in float: no rounding, contrast scales exactly
  cv::cvtColor(bgr_unit, grey, cv::COLOR_BGR2GRAY);
  if (p.magnification > 0.0f) {
    const double scale = p.cell_size / static_cast<double>(p.magnification);
    const double sigma = std::sqrt(std::max(0.0, scale * scale - 0.25));
    if (sigma > 0.0) {
      const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));  // 3σ: 99.7% of the mass
      cv::GaussianBlur(grey, grey, cv::Size(2 * radius + 1, 2 * radius + 1), sigma, sigma, cv::BORDER_REFLECT);
    }
  }
  return grey;
}

// Each pixel's gradient magnitude, split between its two nearest orientation bins, into
// `grid` at offset (pad, pad). Central differences inside, one-sided at the image edges.
void bin_gradients(const cv::Mat& grey, int pad, OrientationGrid& grid) {
  const int w = grey.cols, h = grey.rows;
  constexpr float bins_per_radian = static_cast<float>(kO / (2.0 * std::numbers::pi));
  parallel_for(0, h, [&](std::ptrdiff_t yy) {
    const int y = static_cast<int>(yy);
    const int up = std::max(y - 1, 0), down = std::min(y + 1, h - 1);
    const float y_step = down - up > 0 ? 1.0f / static_cast<float>(down - up) : 0.0f;
    const float* above = grey.ptr<float>(up);
    const float* here = grey.ptr<float>(y);
    const float* below = grey.ptr<float>(down);
    float* out = grid.row(y + pad) + static_cast<std::size_t>(pad) * kO;
    for (int x = 0; x < w; ++x) {
      const int left = std::max(x - 1, 0), right = std::min(x + 1, w - 1);
      const float x_step = right - left > 0 ? 1.0f / static_cast<float>(right - left) : 0.0f;
      const float gx = (here[right] - here[left]) * x_step;
      const float gy = (below[x] - above[x]) * y_step;  // y down the image
      const float magnitude = std::hypot(gx, gy);
      if (magnitude == 0.0f) continue;
      float angle = std::atan2(gy, gx);  // (-π, π], from +x towards +y
      if (angle < 0.0f) angle += static_cast<float>(2.0 * std::numbers::pi);
      const float t = angle * bins_per_radian;  // in [0, 8]; bin o is centred on t = o
      const int lower = static_cast<int>(std::floor(t));
      const float upper_share = t - static_cast<float>(lower);
      float* bins = out + static_cast<std::size_t>(x) * kO;
      bins[lower % kO] += magnitude * (1.0f - upper_share);
      bins[(lower + 1) % kO] += magnitude * upper_share;
    }
  });
}

// The spatial weights of one cell along one axis. Lowe's trilinear interpolation gives
// a sample at distance d (px) from a cell centre the weight max(0, 1 - |d| / s): a tent
// of support 2s, so each sample is shared bilinearly by the 2 x 2 nearest cell centres.
// Cell centres, at (c - 1.5)s from the pixel, fall on pixel centres for even s and
// halfway between them for odd s, so the taps are the tent sampled at integer distances
// (2s - 1 taps, 1/s at the ends) or at half-integer ones (2s taps, 1/(2s) at the ends).
// Either way they are symmetric and sum to s, as the box of s samples they replace did.
std::vector<float> tent_taps(int s) {
  const int taps = 2 * s - 1 + s % 2;
  const double centre = (taps - 1) / 2.0;
  std::vector<float> weights(static_cast<std::size_t>(taps));
  for (int t = 0; t < taps; ++t)
    weights[static_cast<std::size_t>(t)] = static_cast<float>((s - std::abs(t - centre)) / s);
  return weights;
}

// out[i] = Σ_t tent[t] · in[i + t] for i in [0, count): the tent-weighted sum of a cell
// whose first tap is tap i; `stride` floats between taps, 8 interleaved bins per tap.
void tent_filter(const float* in, float* out, int count, const std::vector<float>& tent, std::size_t stride) {
  for (int i = 0; i < count; ++i) {
    const float* tap = in + static_cast<std::size_t>(i) * stride;
    float sum[kO] = {};
    for (std::size_t j = 0; j < tent.size(); ++j) {
      const float* t = tap + j * stride;
      const float weight = tent[j];
      for (int o = 0; o < kO; ++o) sum[o] += weight * t[o];
    }
    float* dst = out + static_cast<std::size_t>(i) * stride;
    for (int o = 0; o < kO; ++o) dst[o] = sum[o];
  }
}

float sum_of(const float (&values)[kO]) {
  float sum = 0.0f;
  for (float v : values) sum += v;
  return sum;
}

}  // namespace

DescriptorImage dense_sift(const cv::Mat& bgr8, const DenseSiftParams& params) {
  check_input(bgr8, params);
  const int w = bgr8.cols, h = bgr8.rows, s = params.cell_size;
  // The 128 floats per pixel of the output (239 MB for 1241 x 376) take a good part of
  // the run time just to be zero-filled and paged in by DescriptorImage's constructor,
  // single-threaded; do that on a thread of its own while the histograms are built.
  std::future<DescriptorImage> output =
      std::async(std::launch::async, [w, h] { return DescriptorImage(w, h, kSiftDims); });
  const cv::Mat grey = smoothed_grey(bgr8, params);

  // Cell histograms at every grid position, by a separable tent (rows, then columns):
  // cells(k, r) is the tent-weighted sum of `binned` over taps [k, k + T) × [r, r + T)
  // (T = tent.size()), centred on tap k + (T - 1)/2, and cell (cx, cy) of pixel (x, y) is
  // cells(x + cx·s, y + cy·s). `binned` has a zero margin of pad = (5s - 1)/2 all round:
  // pixel x sits on tap x + pad, so that centre is (cx - 1.5)s from it (pad = 1.5s +
  // (T - 1)/2), and the last tap of the last cell, x + 3s + T - 1, is inside the grid. The
  // window thus reaches 2.5s - 1/2 px from the pixel (the outer cells' tents), not 2s.
  const std::vector<float> tent = tent_taps(s);
  const int pad = (5 * s - 1) / 2;
  OrientationGrid binned(w + 2 * pad, h + 2 * pad);
  bin_gradients(grey, pad, binned);

  // Only the rows of `binned` holding image pixels can be non-zero, so only those are
  // row-filtered.
  OrientationGrid row_sums(w + 3 * s, binned.height);
  parallel_for(pad, pad + h, [&](std::ptrdiff_t r) {
    tent_filter(binned.row(static_cast<int>(r)), row_sums.row(static_cast<int>(r)), row_sums.width, tent, kO);
  });
  OrientationGrid cells(w + 3 * s, h + 3 * s);
  const std::size_t grid_stride = static_cast<std::size_t>(row_sums.width) * kO;
  parallel_for(0, cells.height, [&](std::ptrdiff_t r) {
    // Column filter: each of the row's width·8 values is a column of its own.
    const float* in = row_sums.row(static_cast<int>(r));
    float* out = cells.row(static_cast<int>(r));
    const auto n = static_cast<std::ptrdiff_t>(grid_stride);
    for (std::ptrdiff_t i = 0; i < n; ++i) out[i] = 0.0f;
    for (std::size_t j = 0; j < tent.size(); ++j) {
      const float* tap_row = in + static_cast<std::ptrdiff_t>(j) * n;
      const float weight = tent[j];
      for (std::ptrdiff_t i = 0; i < n; ++i) out[i] += weight * tap_row[i];
    }
  });

  // Gaussian weight of each cell, at its centre: σ = half the window width = 2s (Lowe
  // §6.1), evaluated once per cell rather than per sample (VLFeat's flat window).
  std::array<float, kSiftCells * kSiftCells> cell_weight{};
  const double sigma = 2.0 * s;
  for (int cy = 0; cy < kSiftCells; ++cy)
    for (int cx = 0; cx < kSiftCells; ++cx) {
      const double dx = (cx - 1.5) * s, dy = (cy - 1.5) * s;
      cell_weight[static_cast<std::size_t>(cy * kSiftCells + cx)] =
          static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma)));
    }

  DescriptorImage out = output.get();
  const float min_norm = params.min_norm, clip = params.clip;
  parallel_for(0, h, [&](std::ptrdiff_t yy) {
    const int y = static_cast<int>(yy);
    alignas(32) float d[kSiftDims];
    for (int x = 0; x < w; ++x) {
      // Partial sums per orientation (not one running sum) so the loops vectorise.
      float norm2[kO] = {};
      for (int cy = 0; cy < kSiftCells; ++cy) {
        const float* cell_row = cells.row(y + cy * s);
        for (int cx = 0; cx < kSiftCells; ++cx) {
          const float weight = cell_weight[static_cast<std::size_t>(cy * kSiftCells + cx)];
          const float* src = cell_row + static_cast<std::size_t>(x + cx * s) * kO;
          float* dst = d + (cy * kSiftCells + cx) * kO;
          for (int o = 0; o < kO; ++o) {
            dst[o] = weight * src[o];
            norm2[o] += dst[o] * dst[o];
          }
        }
      }
      float* result = out.at(x, y);  // already all-zero
      const float norm = std::sqrt(sum_of(norm2));
      if (norm == 0.0f || norm < min_norm) continue;
      // Normalise, clip, renormalise. The clipped vector keeps every non-zero entry
      // (clip > 0), so its norm is positive.
      const float inverse = 1.0f / norm;
      float clipped2[kO] = {};
      for (int i = 0; i < kSiftDims; i += kO)
        for (int o = 0; o < kO; ++o) {
          d[i + o] = std::min(d[i + o] * inverse, clip);
          clipped2[o] += d[i + o] * d[i + o];
        }
      const float renorm = 1.0f / std::sqrt(sum_of(clipped2));
      for (int i = 0; i < kSiftDims; ++i) result[i] = d[i] * renorm;
    }
  });
  return out;
}

}  // namespace matchboost::features
