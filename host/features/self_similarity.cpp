#include "host/features/self_similarity.hpp"

#include "host/features/input_check.hpp"
#include "util/parallel.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace matchboost::features {
namespace {

struct Offset {
  int dx, dy;
};

// Output rows per parallel work item. Each item re-reads patch_radius rows above and
// below its band for every offset, so taller bands waste less; 16 rows keep a band's
// running buffers (a few rows of floats) in L1/L2.
constexpr int kBandRows = 16;

void validate(const cv::Mat& bgr8, const SelfSimilarityParams& p) {
  require_bgr8(bgr8, "self_similarity");
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("self_similarity: " + what);
  };
  require(p.patch_radius >= 0, "patch_radius must be >= 0, got " + std::to_string(p.patch_radius));
  // Bounded so that every SSD, at most (2r+1)^2 * 255^2, is an exact integer in float.
  require(p.patch_radius <= 7, "patch_radius must be <= 7 (SSDs exact in float), got " + std::to_string(p.patch_radius));
  // The upper bound keeps the offset count (~3 radius^2) and squared radii sane.
  require(p.region_radius >= 1 && p.region_radius <= 1000,
          "region_radius must be in [1, 1000], got " + std::to_string(p.region_radius));
  require(p.angle_bins >= 1, "angle_bins must be >= 1, got " + std::to_string(p.angle_bins));
  require(p.radius_bins >= 1 && p.radius_bins <= 16,
          "radius_bins must be in [1, 16], got " + std::to_string(p.radius_bins));
  require(p.var_noise > 0.0 && std::isfinite(p.var_noise),
          "var_noise must be a finite number > 0, got " + std::to_string(p.var_noise));
  require(p.dense_radius >= 0, "dense_radius must be >= 0, got " + std::to_string(p.dense_radius));
  require(p.outer_stride >= 1, "outer_stride must be >= 1, got " + std::to_string(p.outer_stride));
}

// The angular sector of a nonzero offset, as documented in the header: sector k is
// centred on k w (w = 2 pi / angle_bins) and holds angles in ((k - 1/2) w, (k + 1/2) w).
int sector_of(Offset q, int angle_bins) {
  const int n = angle_bins;
  // A lattice offset can lie exactly on a boundary (a rational multiple of pi) only on
  // an axis or a diagonal: tan of a rational multiple of pi is rational only at 0 and +-1
  // (Niven). Those directions are multiples of 45 degrees and are handled exactly, in
  // integers; every other one is far from a boundary compared with atan2's rounding.
  if (q.dx == 0 || q.dy == 0 || std::abs(q.dx) == std::abs(q.dy)) {
    double angle = std::atan2(double(q.dy), double(q.dx));
    if (angle < 0) angle += 2 * std::numbers::pi;
    const int m = static_cast<int>(std::lround(angle / (std::numbers::pi / 4))) % 8;  // angle = m * 45 degrees
    // angle / w + 1/2 = (m n + 4) / 8; the sector is its floor, unless that is exact.
    const int eighths = m * n + 4;
    if (eighths % 8 != 0) return (eighths / 8) % n;
    // On the boundary between sectors j - 1 and j: take the one whose centre is nearer
    // the x axis (see the header for why). In units of w / 2, centre k sits at 2k and the
    // x axis at the multiples of n.
    const int above = (eighths / 8) % n, below = (above + n - 1) % n;
    auto from_x_axis = [n](int k) { return std::min((2 * k) % n, n - (2 * k) % n); };
    return from_x_axis(below) < from_x_axis(above) ? below : above;
  }
  double angle = std::atan2(double(q.dy), double(q.dx));
  if (angle < 0) angle += 2 * std::numbers::pi;
  return static_cast<int>(std::floor(angle / (2 * std::numbers::pi / n) + 0.5)) % n;
}

// The log-polar bin of a nonzero offset within the region, as documented in the header.
int bin_of(Offset q, const SelfSimilarityParams& p) {
  const double r2 = double(q.dx) * q.dx + double(q.dy) * q.dy;
  int ring = p.radius_bins - 1;
  for (int i = 0; i < p.radius_bins - 1; ++i) {
    const double outer = p.region_radius / std::ldexp(1.0, p.radius_bins - 1 - i);  // exact: division by 2^k
    if (r2 <= outer * outer) {
      ring = i;
      break;
    }
  }
  return ring * p.angle_bins + sector_of(q, p.angle_bins);
}

// The sampled offsets of every bin; throws if a bin gets none.
std::vector<std::vector<Offset>> offsets_by_bin(const SelfSimilarityParams& p) {
  std::vector<std::vector<Offset>> bins(static_cast<std::size_t>(self_similarity_dims(p)));
  const int r = p.region_radius;
  const int dense = std::min(p.dense_radius, r);  // any larger value means "all offsets"
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int r2 = dx * dx + dy * dy;
      if (r2 == 0 || r2 > r * r) continue;
      if (r2 > dense * dense && (dx % p.outer_stride != 0 || dy % p.outer_stride != 0)) continue;
      bins[static_cast<std::size_t>(bin_of({dx, dy}, p))].push_back({dx, dy});
    }
  for (std::size_t b = 0; b < bins.size(); ++b)
    if (bins[b].empty())
      throw std::invalid_argument("self_similarity: no sampled offset falls in bin " + std::to_string(b) +
                                  " (ring " + std::to_string(b / std::size_t(p.angle_bins)) +
                                  "); use a larger region_radius or dense_radius, fewer bins, or outer_stride 1");
  return bins;
}

// The grey image, padded by replicating its border, and the pixel (0, 0)'s position in it.
struct PaddedGrey {
  cv::Mat values;  // CV_32F, integer grey levels
  int pad;
  int width, height;  // of the unpadded image
};

// One band of output rows [y0, y0 + rows) and its working buffers.
struct Band {
  int y0, rows;
  std::vector<float> column_sums;  // width + 2 patch_radius: the patch-column sums of one output row
};

// Computes SSD(q) for every pixel of the band and folds it into acc (rows x width,
// row-major) with combine(acc, ssd). The squared differences are box-filtered with
// running sums down the columns and a direct sum along the row; every partial sum is
// an exact integer in float, so the running sums do not drift. The patch radius is a
// template parameter so that the row sum unrolls and the loop stays in registers.
template <int kPatchRadius, typename Combine>
void fold_offset(const PaddedGrey& g, Offset q, Band& band, float* acc, Combine combine) {
  constexpr int kTaps = 2 * kPatchRadius + 1;
  const int span = g.width + 2 * kPatchRadius;
  const int x_begin = g.pad - kPatchRadius;  // padded column of column_sums[0]
  float* sums = band.column_sums.data();
  auto row_pair = [&](int v) {  // pointers to padded row v at x_begin and its shifted copy
    return std::pair{g.values.ptr<float>(v) + x_begin, g.values.ptr<float>(v + q.dy) + x_begin + q.dx};
  };

  std::fill(sums, sums + span, 0.0f);
  const int first_row = band.y0 + g.pad - kPatchRadius;
  for (int v = first_row; v < first_row + kTaps; ++v) {
    const auto [a, b] = row_pair(v);
    for (int u = 0; u < span; ++u) sums[u] += (a[u] - b[u]) * (a[u] - b[u]);
  }
  for (int r = 0; r < band.rows; ++r) {
    float* out = acc + static_cast<std::ptrdiff_t>(r) * g.width;
    for (int x = 0; x < g.width; ++x) {
      float ssd = sums[x];
      for (int i = 1; i < kTaps; ++i) ssd += sums[x + i];
      out[x] = combine(out[x], ssd);
    }
    if (r + 1 == band.rows) break;
    // Slide the patch window one row down: add the entering row, drop the leaving one.
    const auto [a_in, b_in] = row_pair(first_row + r + kTaps);
    const auto [a_out, b_out] = row_pair(first_row + r);
    for (int u = 0; u < span; ++u) {
      const float d_in = a_in[u] - b_in[u], d_out = a_out[u] - b_out[u];
      sums[u] += d_in * d_in - d_out * d_out;
    }
  }
}

// fold_offset for a run-time patch radius (validated to [0, 7]).
template <typename Combine>
void fold_offset(const PaddedGrey& g, int patch_radius, Offset q, Band& band, float* acc, Combine combine) {
  switch (patch_radius) {
    case 0: return fold_offset<0>(g, q, band, acc, combine);
    case 1: return fold_offset<1>(g, q, band, acc, combine);
    case 2: return fold_offset<2>(g, q, band, acc, combine);
    case 3: return fold_offset<3>(g, q, band, acc, combine);
    case 4: return fold_offset<4>(g, q, band, acc, combine);
    case 5: return fold_offset<5>(g, q, band, acc, combine);
    case 6: return fold_offset<6>(g, q, band, acc, combine);
    case 7: return fold_offset<7>(g, q, band, acc, combine);
    default: throw std::logic_error("self_similarity: patch_radius outside the validated range");
  }
}

void describe_band(const PaddedGrey& g, const SelfSimilarityParams& p, const std::vector<std::vector<Offset>>& bins,
                   int y0, DescriptorImage& out) {
  const int w = g.width;
  Band band{y0, std::min(kBandRows, g.height - y0), std::vector<float>(std::size_t(w + 2 * p.patch_radius))};
  const std::size_t band_pixels = std::size_t(band.rows) * std::size_t(w);

  // var_auto: the largest SSD over the 8 one-pixel shifts; the normaliser is its max
  // with var_noise (kept as a reciprocal).
  std::vector<float> normaliser(band_pixels, 0.0f);
  auto max_of = [](float a, float b) { return a < b ? b : a; };
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx != 0 || dy != 0) fold_offset(g, p.patch_radius, {dx, dy}, band, normaliser.data(), max_of);
  const auto var_noise = static_cast<float>(p.var_noise);
  for (float& v : normaliser) v = 1.0f / std::max(var_noise, v);

  // Per bin, the smallest SSD over its offsets (the largest S), scaled by the normaliser.
  std::vector<float> smallest(band_pixels);
  auto min_of = [](float a, float b) { return b < a ? b : a; };
  for (std::size_t b = 0; b < bins.size(); ++b) {
    std::fill(smallest.begin(), smallest.end(), std::numeric_limits<float>::infinity());
    for (const Offset q : bins[b]) fold_offset(g, p.patch_radius, q, band, smallest.data(), min_of);
    for (int r = 0; r < band.rows; ++r)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(r) * std::size_t(w) + std::size_t(x);
        out.at(x, y0 + r)[b] = smallest[i] * normaliser[i];
      }
  }

  // S_b / max S = exp(-(d_b - d_min)) with d = SSD / normaliser.
  for (int r = 0; r < band.rows; ++r)
    for (int x = 0; x < w; ++x) {
      float* d = out.at(x, y0 + r);
      const float d_min = *std::min_element(d, d + out.dims);
      for (int b = 0; b < out.dims; ++b) d[b] = std::exp(d_min - d[b]);
    }
}

}  // namespace

int self_similarity_dims(const SelfSimilarityParams& params) { return params.angle_bins * params.radius_bins; }

DescriptorImage self_similarity(const cv::Mat& bgr8, const SelfSimilarityParams& params) {
  validate(bgr8, params);
  const std::vector<std::vector<Offset>> bins = offsets_by_bin(params);

  cv::Mat grey, padded8;
  cv::cvtColor(bgr8, grey, cv::COLOR_BGR2GRAY);
  const int pad = params.region_radius + params.patch_radius;
  cv::copyMakeBorder(grey, padded8, pad, pad, pad, pad, cv::BORDER_REPLICATE);
  PaddedGrey g{cv::Mat(), pad, bgr8.cols, bgr8.rows};
  padded8.convertTo(g.values, CV_32F);

  DescriptorImage out(bgr8.cols, bgr8.rows, self_similarity_dims(params));
  const int band_count = (bgr8.rows + kBandRows - 1) / kBandRows;
  parallel_for(0, band_count, [&](std::ptrdiff_t band) {
    describe_band(g, params, bins, static_cast<int>(band) * kBandRows, out);
  });
  return out;
}

}  // namespace matchboost::features
