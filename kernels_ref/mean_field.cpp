#include "kernels_ref/mean_field.hpp"

#include "crf_messages.inc"
#include "kernels_ref/exp_nonpositive.hpp"
#include "kernels_ref/local_planes.hpp"
#include "util/parallel.hpp"
#include "util/splitmix64.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

constexpr int kMoments = 6;              // Q, xQ, yQ, x²Q, xyQ, y²Q per label
constexpr double kTruncation = MB_CRF_TRUNCATION;          // shared with shaders/crf/crf_messages.comp
constexpr double kNegligibleMass = MB_CRF_NEGLIGIBLE_MASS;

std::size_t index(std::size_t pixel, int labels, int label) {
  return pixel * static_cast<std::size_t>(labels) + static_cast<std::size_t>(label);
}

void check_sizes(const CrfImage& image, std::span<const float> q, int labels, std::span<const float> slopes,
                 std::span<const float> messages) {
  const std::size_t n = image.pixels();
  if (labels < 1 || image.colour.size() != 3 * n || q.size() != n * static_cast<std::size_t>(labels) ||
      messages.size() != q.size() || !(slopes.empty() || slopes.size() == 2 * n))
    throw std::invalid_argument("mean field: sizes of image (" + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + "), marginals, slopes and messages disagree");
}

// Pixel coordinates about the image centre: the second moments then stay small enough
// in float for their differences (variances) to keep ~5 significant digits.
double centred_x(const CrfImage& image, std::size_t i) {
  return static_cast<double>(i % static_cast<std::size_t>(image.width)) - 0.5 * (image.width - 1);
}
double centred_y(const CrfImage& image, std::size_t i) {
  return static_cast<double>(i / static_cast<std::size_t>(image.width)) - 0.5 * (image.height - 1);
}

void check_label_grid(int labels, int columns, std::span<const float> slopes) {
  if (columns < 1 || labels % columns != 0)
    throw std::invalid_argument("mean field: " + std::to_string(labels) + " labels are no grid " + std::to_string(columns) +
                                " wide");
  if (!slopes.empty()) throw std::invalid_argument("mean field: a label grid has no local planes (planarity off)");
}

// The Gaussian label compatibility without planes, w(k) = exp(-k²/2σ²) for label
// distances k = 0 .. floor(kTruncation σ): the weights of the flat and grid messages.
std::vector<double> truncated_gaussian_weights(double s2) {
  const int reach = static_cast<int>(std::floor(kTruncation * std::sqrt(s2)));
  std::vector<double> w(static_cast<std::size_t>(reach) + 1);
  for (int k = 0; k <= reach; ++k) w[static_cast<std::size_t>(k)] = std::exp(-k * k / (2.0 * s2));
  return w;
}

// The grid compatibility: per pixel, M(l) = Σ_l' a(l') w(|Δcol|) w(|Δrow|) over the
// sources within the truncation of target l in both axes, w(k) = exp(-k²/2σ²)
// (σ² < 1/kTruncation² reaches no neighbour: w = [1]). values: a, pixels x labels, in;
// M out (each pixel's a is read whole before its M is written).
// The truncation is a box and the weight a product, so the sum is taken as two 1-D
// passes (along the columns of each grid row, then along the rows): 2(2 reach + 1)
// products per target instead of (2 reach + 1)², the same terms in another order.
void grid_messages_in_place(std::span<float> values, int labels, int columns, float sigma_pln) {
  const int rows = labels / columns;
  const std::vector<double> w = truncated_gaussian_weights(static_cast<double>(sigma_pln) * sigma_pln);
  const int reach = static_cast<int>(w.size()) - 1;
  const auto weight = [&w](int from, int to) { return w[static_cast<std::size_t>(std::abs(from - to))]; };
  const auto ul = static_cast<std::size_t>(labels);
  parallel_for(0, static_cast<std::ptrdiff_t>(values.size() / ul), [&](std::ptrdiff_t pi) {
    float* pixel = values.data() + static_cast<std::size_t>(pi) * ul;  // a in, M out
    thread_local std::vector<double> along_row;  // [grid row][target column], per worker
    along_row.assign(ul, 0.0);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < columns; ++c) {
        const double source = pixel[r * columns + c];
        if (!(source > kNegligibleMass)) continue;
        for (int col = std::max(0, c - reach); col <= std::min(columns - 1, c + reach); ++col)
          along_row[static_cast<std::size_t>(r * columns + col)] += source * weight(c, col);
      }
    for (int row = 0; row < rows; ++row)
      for (int col = 0; col < columns; ++col) {
        double sum = 0.0;
        for (int r = std::max(0, row - reach); r <= std::min(rows - 1, row + reach); ++r)
          sum += along_row[static_cast<std::size_t>(r * columns + col)] * weight(r, row);
        pixel[row * columns + col] = static_cast<float>(sum);
      }
  });
}

// Without planes every source label's compatibility is the same Gaussian of l - source,
// an integer: M(l) = Σ_k w(|k|) a(l + k) over |k| <= reach, a 1-D convolution of each
// pixel's masses (those not above kNegligibleMass taken as 0, as the planar messages skip
// them) with one weight table, in float, one contiguous (vectorisable) pass per offset k.
// values: a in, M out (each pixel's a is copied out before its M is written).
void flat_messages_in_place(std::span<float> values, int labels, double s2_plane) {
  const std::vector<double> table = truncated_gaussian_weights(s2_plane);
  const std::vector<float> w(table.begin(), table.end());
  const int reach = static_cast<int>(w.size()) - 1;
  const auto ul = static_cast<std::size_t>(labels), ur = static_cast<std::size_t>(reach);
  parallel_for(0, static_cast<std::ptrdiff_t>(values.size() / ul), [&](std::ptrdiff_t pi) {
    float* pixel = values.data() + static_cast<std::size_t>(pi) * ul;  // a in, M out
    thread_local std::vector<float> padded;  // reach zeros, the masses, reach zeros; per worker
    padded.assign(ul + 2 * ur, 0.0f);
    for (std::size_t l = 0; l < ul; ++l) padded[ur + l] = pixel[l] > kNegligibleMass ? pixel[l] : 0.0f;
    for (std::size_t l = 0; l < ul; ++l) pixel[l] = w[0] * padded[ur + l];
    for (std::size_t k = 1; k <= ur; ++k) {
      const float* below = padded.data() + ur - k;
      const float* above = padded.data() + ur + k;
      for (std::size_t l = 0; l < ul; ++l) pixel[l] += w[k] * (below[l] + above[l]);
    }
  });
}

// Reductions over a pixel's labels in kLanes interleaved partial results, combined in a
// fixed order: the same bits on every run and platform, and loops the compiler turns
// into SIMD code (a single running sum or minimum is a serial dependency chain, which
// it may not reorder without -ffast-math).
constexpr std::size_t kLanes = 8;

template <typename Combine>
float lane_reduce(std::span<const float> values, float identity, Combine combine) {
  float lane[kLanes];
  std::fill_n(lane, kLanes, identity);
  std::size_t l = 0;
  for (; l + kLanes <= values.size(); l += kLanes)
    for (std::size_t k = 0; k < kLanes; ++k) lane[k] = combine(lane[k], values[l + k]);
  for (std::size_t k = 0; l + k < values.size(); ++k) lane[k] = combine(lane[k], values[l + k]);
  for (std::size_t width = kLanes / 2; width > 0; width /= 2)
    for (std::size_t k = 0; k < width; ++k) lane[k] = combine(lane[k], lane[k + width]);
  return lane[0];
}

float lane_sum(std::span<const float> values) {
  return lane_reduce(values, 0.0f, [](float a, float b) { return a + b; });
}
float lane_min(std::span<const float> values) {
  return lane_reduce(values, INFINITY, [](float a, float b) { return b < a ? b : a; });
}
float lane_max(std::span<const float> values) {  // of values >= 0
  return lane_reduce(values, 0.0f, [](float a, float b) { return b > a ? b : a; });
}

}  // namespace

std::vector<float> crf_features(const CrfImage& image, const CrfParams& params) {
  if (!(params.sigma_loc > 0.0f) || !(params.sigma_app > 0.0f) || !(params.sigma_pln > 0.0f))
    throw std::invalid_argument("CRF: sigma_app, sigma_loc and sigma_pln must be positive");
  const std::size_t n = image.pixels();
  std::vector<float> features(5 * n);
  for (std::size_t i = 0; i < n; ++i) {
    features[5 * i] = static_cast<float>(i % static_cast<std::size_t>(image.width)) / params.sigma_loc;
    features[5 * i + 1] = static_cast<float>(i / static_cast<std::size_t>(image.width)) / params.sigma_loc;
    for (std::size_t c = 0; c < 3; ++c) features[5 * i + 2 + c] = image.colour[3 * i + c] / params.sigma_app;
  }
  return features;
}

NormalisedFilter lattice_filter(const PermutohedralLattice& lattice) {
  // The filter keeps its lattice buffers from call to call (shared by its copies).
  return [&lattice, scratch = std::make_shared<LatticeScratch>()](std::span<const float> in, int channels,
                                                                  std::span<float> out) {
    lattice.filter_normalised(in, channels, out, *scratch);
  };
}

NormalisedFilter brute_force_filter(std::span<const float> features, int dims) {
  return [features, dims](std::span<const float> in, int channels, std::span<float> out) {
    gaussian_filter_brute_force(features, dims, in, channels, out);
  };
}

void filtered_messages(const NormalisedFilter& filter, const CrfImage& image, std::span<const float> q, int labels,
                       std::span<const float> slopes, float sigma_pln, std::span<float> messages, int label_columns) {
  MessageScratch scratch;
  filtered_messages(filter, image, q, labels, slopes, sigma_pln, messages, label_columns, scratch);
}

void filtered_messages(const NormalisedFilter& filter, const CrfImage& image, std::span<const float> q, int labels,
                       std::span<const float> slopes, float sigma_pln, std::span<float> messages, int label_columns,
                       MessageScratch& scratch) {
  check_sizes(image, q, labels, slopes, messages);
  std::vector<float>& values = scratch.values;
  std::vector<float>& filtered = scratch.filtered;
  if (label_columns > 0) check_label_grid(labels, label_columns, slopes);
  if (slopes.empty()) {
    // One value channel per label: the k̂-weighted masses a_i(l'), filtered into the
    // messages' buffer (no second pixels x labels buffer), then the label compatibility
    // per pixel in place, on the label grid or along the one label axis.
    filter(q, labels, messages);
    if (label_columns > 0)
      grid_messages_in_place(messages, labels, label_columns, sigma_pln);
    else
      flat_messages_in_place(messages, labels, static_cast<double>(sigma_pln) * sigma_pln);
    return;
  }
  const std::size_t n = image.pixels();
  const auto ul = static_cast<std::size_t>(labels);
  const double s2_plane = static_cast<double>(sigma_pln) * sigma_pln;
  constexpr auto um = static_cast<std::size_t>(kMoments);

  // Per pixel, moment k of label l at [k * labels + l]. The buffers are written whole
  // (below and by the filter) on every call.
  filtered.resize(n * um * ul);
  values.resize(filtered.size());
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t pi) {
    const auto i = static_cast<std::size_t>(pi);
    const auto x = static_cast<float>(centred_x(image, i)), y = static_cast<float>(centred_y(image, i));
    const float factor[kMoments] = {1.0f, x, y, x * x, x * y, y * y};
    for (std::size_t k = 0; k < um; ++k)
      for (std::size_t l = 0; l < ul; ++l) values[(i * um + k) * ul + l] = factor[k] * q[i * ul + l];
  });
  filter(values, kMoments * labels, filtered);

  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t pi) {
    const auto i = static_cast<std::size_t>(pi);
    const float* f = filtered.data() + i * um * ul;
    float* out = messages.data() + i * ul;
    std::fill_n(out, ul, 0.0f);
    const double px = slopes[2 * i], py = slopes[2 * i + 1];
    const double xi = centred_x(image, i), yi = centred_y(image, i);
    for (int source = 0; source < labels; ++source) {
      const double a = f[source];
      if (!(a > kNegligibleMass)) continue;
      const auto at = [&](std::size_t k) { return static_cast<double>(f[k * ul + static_cast<std::size_t>(source)]) / a; };
      const double ex = at(1), ey = at(2);
      const double vxx = at(3) - ex * ex, vxy = at(4) - ex * ey, vyy = at(5) - ey * ey;
      const double shift = px * (ex - xi) + py * (ey - yi);
      const double variance = std::max(0.0, px * px * vxx + 2.0 * px * py * vxy + py * py * vyy);
      const double s2 = s2_plane + variance, amplitude = a * std::sqrt(s2_plane / s2);
      const double centre = source - shift, reach = kTruncation * std::sqrt(s2);
      const int lo = std::max(0, static_cast<int>(std::ceil(centre - reach)));
      const int hi = std::min(labels - 1, static_cast<int>(std::floor(centre + reach)));
      if (lo > hi) continue;
      // exp(-(l - c)²/2s²) along l by recurrence (3 exp() per source label, not one per
      // label): g(l+1) = g(l) r(l), r(l+1) = r(l) exp(-1/s²).
      const double t = lo - centre;
      double g = amplitude * std::exp(-t * t / (2.0 * s2)), ratio = std::exp(-(2.0 * t + 1.0) / (2.0 * s2));
      const double step = std::exp(-1.0 / s2);
      for (int l = lo; l <= hi; ++l) {
        out[l] += static_cast<float>(g);
        g *= ratio;
        ratio *= step;
      }
    }
  });
}

void exact_messages(const CrfImage& image, const CrfParams& params, std::span<const float> q, int labels,
                    std::span<const float> slopes, std::span<float> messages) {
  check_sizes(image, q, labels, slopes, messages);
  const std::size_t n = image.pixels();
  const auto ul = static_cast<std::size_t>(labels);
  const double loc = 1.0 / (2.0 * params.sigma_loc * params.sigma_loc);
  const double app = 1.0 / (2.0 * params.sigma_app * params.sigma_app);
  const double pln = 1.0 / (2.0 * params.sigma_pln * params.sigma_pln);
  if (params.label_columns > 0) check_label_grid(labels, params.label_columns, slopes);
  const auto columns = static_cast<std::size_t>(std::max(params.label_columns, 0));
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t pi) {
    const auto i = static_cast<std::size_t>(pi);
    const double px = slopes.empty() ? 0.0 : slopes[2 * i], py = slopes.empty() ? 0.0 : slopes[2 * i + 1];
    std::vector<double> sum(ul, 0.0);
    double norm = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = centred_x(image, j) - centred_x(image, i), dy = centred_y(image, j) - centred_y(image, i);
      double c2 = 0.0;
      for (std::size_t c = 0; c < 3; ++c) {
        const double diff = static_cast<double>(image.colour[3 * i + c]) - image.colour[3 * j + c];
        c2 += diff * diff;
      }
      const double k = std::exp(-(dx * dx + dy * dy) * loc - c2 * app);
      norm += k;
      const double shift = px * dx + py * dy;
      for (std::size_t source = 0; source < ul; ++source) {
        const double w = k * q[j * ul + source];
        if (w == 0.0) continue;
        for (std::size_t l = 0; l < ul; ++l) {
          double r2 = 0.0;
          if (columns > 0) {  // distance on the label grid
            const double dc = static_cast<double>(source % columns) - static_cast<double>(l % columns);
            const double dr = static_cast<double>(source / columns) - static_cast<double>(l / columns);
            r2 = dc * dc + dr * dr;
          } else {
            const double r = static_cast<double>(source) - static_cast<double>(l) - shift;
            r2 = r * r;
          }
          sum[l] += w * std::exp(-r2 * pln);
        }
      }
    }
    for (std::size_t l = 0; l < ul; ++l) messages[i * ul + l] = static_cast<float>(sum[l] / norm);
  });
}

float mean_field_update(std::span<const float> unary, std::span<const float> messages, float weight, int labels,
                        std::span<float> q) {
  if (labels < 1 || unary.size() != q.size() || unary.size() % static_cast<std::size_t>(labels) != 0 ||
      !(messages.empty() || messages.size() == q.size()))
    throw std::invalid_argument("mean field update: unary, messages and marginals differ in size");
  const auto ul = static_cast<std::size_t>(labels);
  const std::size_t n = unary.size() / ul;
  std::vector<float> row_change(n, 0.0f);
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t pi) {
    const auto i = static_cast<std::size_t>(pi);
    thread_local std::vector<float> energy;  // per worker, not per pixel
    energy.resize(ul);
    float* e = energy.data();
    const float* u = unary.data() + i * ul;
    float* qi = q.data() + i * ul;
    // In float, as the shader: an energy's rounding moves its marginal by a relative
    // 6e-8 x |energy| (MeanFieldUpdate.FloatSoftmaxMatchesOneInDouble bounds it), and
    // the loops below compile to SIMD code. A +inf unary stays +inf (the messages are
    // finite).
    if (messages.empty())
      std::copy_n(u, ul, e);
    else
      for (std::size_t l = 0; l < ul; ++l) e[l] = u[l] - weight * messages[i * ul + l];
    const float least = lane_min(energy);
    if (!std::isfinite(least)) {  // every label excluded: uniform
      std::fill_n(e, ul, 1.0f / static_cast<float>(labels));
    } else {
      for (std::size_t l = 0; l < ul; ++l) e[l] = exp_nonpositive(least - e[l]);  // +inf energy: 0
      const float total = lane_sum(energy);
      for (std::size_t l = 0; l < ul; ++l) e[l] /= total;
    }
    for (std::size_t l = 0; l < ul; ++l) {  // e becomes each marginal's change
      const float updated = e[l];
      e[l] = std::abs(updated - qi[l]);
      qi[l] = updated;
    }
    row_change[i] = lane_max(energy);
  });
  return n == 0 ? 0.0f : *std::max_element(row_change.begin(), row_change.end());
}

std::vector<int> argmax_labels(std::span<const float> q, int labels) {
  const auto ul = static_cast<std::size_t>(labels);
  std::vector<int> best(q.size() / ul, 0);
  for (std::size_t i = 0; i < best.size(); ++i)
    for (int l = 1; l < labels; ++l)
      if (q[index(i, labels, l)] > q[index(i, labels, best[i])]) best[i] = l;
  return best;
}

PlaneFitParams plane_fit_params(const CrfParams& params, int iteration) {
  PlaneFitParams planes;
  planes.sigma_app = params.sigma_app;
  planes.sigma_loc = params.sigma_loc;
  planes.samples = params.ransac_samples;
  planes.hypotheses = params.ransac_hypotheses;
  planes.seed = codebook::derive_seed(params.seed, static_cast<std::uint64_t>(iteration));
  return planes;
}

PlaneFit ransac_plane_fit(const CrfImage& image, const CrfParams& params) {
  return [image, params](int iteration, std::span<const int> argmax) {
    return fit_local_planes(image.width, image.height, image.colour, argmax, plane_fit_params(params, iteration));
  };
}

PlaneFit PlaneRecording::record(PlaneFit fit) {
  return [this, fit = std::move(fit)](int iteration, std::span<const int> argmax) {
    return planes_.emplace_back(fit(iteration, argmax));
  };
}

PlaneFit PlaneRecording::replay() const {
  return [this](int iteration, std::span<const int>) { return planes_.at(static_cast<std::size_t>(iteration)); };
}

MeanFieldResult mean_field(const CrfImage& image, std::span<const float> unary, int labels, const CrfParams& params,
                           MessagePassing passing, const PlaneFit& planes) {
  const std::size_t n = image.pixels();
  if (labels < 1 || unary.size() != n * static_cast<std::size_t>(labels) || image.colour.size() != 3 * n)
    throw std::invalid_argument("mean field: the unary is not " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " x " + std::to_string(labels));
  if (params.iterations < 0) throw std::invalid_argument("mean field: negative iteration count");
  if (params.label_columns > 0 && params.planarity)
    throw std::invalid_argument("mean field: a label grid has no local planes (planarity off)");
  const std::vector<float> features = crf_features(image, params);
  std::unique_ptr<PermutohedralLattice> lattice;
  NormalisedFilter filter;
  if (passing == MessagePassing::lattice) {
    lattice = std::make_unique<PermutohedralLattice>(features, 5);
    filter = lattice_filter(*lattice);
  }

  MeanFieldResult result;
  result.q.assign(unary.size(), 0.0f);
  mean_field_update(unary, {}, 0.0f, labels, result.q);
  std::vector<float> messages(unary.size()), slopes;
  MessageScratch scratch;
  const PlaneFit fit_planes = planes ? planes : ransac_plane_fit(image, params);
  for (int it = 0; it < params.iterations; ++it) {
    const auto start = std::chrono::steady_clock::now();
    if (params.planarity) {
      slopes = fit_planes(it, argmax_labels(result.q, labels));  // its size is checked with the messages'
    }
    if (passing == MessagePassing::lattice)
      filtered_messages(filter, image, result.q, labels, slopes, params.sigma_pln, messages, params.label_columns, scratch);
    else
      exact_messages(image, params, result.q, labels, slopes, messages);
    const float change = mean_field_update(unary, messages, params.weight, labels, result.q);
    result.iteration_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    result.changes.push_back(change);
    ++result.iterations;
    if (change < params.convergence) break;
  }
  return result;
}

}  // namespace matchboost
