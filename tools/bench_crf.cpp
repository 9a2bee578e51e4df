#include "host/crf/device_mean_field.hpp"
#include "host/crf/marginal_agreement.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/disparity.hpp"
#include "tools/bench_stages.hpp"

#include <cmath>
#include <cstdlib>

namespace matchboost::tools {

namespace {

// cost(x, d) = sum of |left(x) - right(x - d)| over B, G, R, / 64: a cheap real-image
// volume (NaN where x - d leaves the right image), so the marginals behave as on real data.
std::vector<float> absolute_difference_volume(const cv::Mat& left, const cv::Mat& right, int labels) {
  std::vector<float> cost;
  cost.reserve(left.total() * static_cast<std::size_t>(labels));
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      for (int d = 0; d < labels; ++d) {
        if (x - d < 0) {
          cost.push_back(NAN);
          continue;
        }
        const cv::Vec3b a = left.at<cv::Vec3b>(y, x), b = right.at<cv::Vec3b>(y, x - d);
        cost.push_back(static_cast<float>(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 64.0f);
      }
  return cost;
}

// The device check (tests/device_crf_test.cpp justifies the bounds): marginals within
// float rounding (kPixelBound) everywhere without planarity; with it, everywhere but on
// kPlanarFraction of the pixels (near-ties decided differently change planes).
constexpr float kTieGap = 1e-4f, kPixelBound = 1e-5f;
constexpr double kPlanarFraction = 0.01;

}  // namespace

std::vector<BenchRow> bench_crf(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                const CrfBenchOptions& options) {
  const std::vector<float> cost = absolute_difference_volume(left, right, options.labels);
  const StereoVolume volume{left.cols, left.rows, options.labels, 0, cost};
  const cv::Mat valid = inverse_match_valid(volume);
  const long long pixels = static_cast<long long>(left.cols) * left.rows;
  std::vector<BenchRow> rows;
  for (const bool planarity : {false, true}) {
    CrfParams params;
    params.iterations = options.iterations;
    params.convergence = 0.0f;  // time every iteration asked for
    params.planarity = planarity;
    std::string variant = std::to_string(options.labels) + " labels";
    variant += planarity ? " planarity" : " flat";
    const MeanFieldResult reference = regularise_stereo(volume, left, valid, params).mean_field;
    // The device directly (as regularise_stereo runs it), for the stats of what stays on the CPU.
    const std::vector<float> colour = crf_colour(left);
    DeviceMeanField device_mean_field(context, {left.cols, left.rows, colour}, options.labels, params);
    const MeanFieldResult device = device_mean_field.run(stereo_unary(volume, valid));
    const DeviceMeanField::Stats& stats = device_mean_field.stats();
    const MarginalAgreement agreement = compare_marginals(reference.q, device.q, options.labels, kTieGap, kPixelBound);
    if (!agreement.acceptable(planarity ? kPlanarFraction : 0.0))
      throw std::runtime_error("crf (" + variant + "): the Vulkan marginals differ from the reference: " + agreement.describe());
    for (const MeanFieldResult* r : {&reference, &device}) {
      const double ms = median(r->iteration_ms);
      const double rate = static_cast<double>(pixels) * options.labels / (ms * 1e-3);
      std::string extra = "\"labels\":" + std::to_string(options.labels) + ",\"iterations\":" + std::to_string(r->iterations) +
                          ",\"ms_per_iteration\":" + std::to_string(ms) + ",\"pixel_labels_per_s\":" + std::to_string(rate);
      if (r == &device) {
        extra += ',';  // appended separately: GCC 12's -Wrestrict false positive on "," + std::string
        extra += agreement.json();
        extra += ",\"cpu_plane_fit_ms\":" + std::to_string(median(stats.planes_ms));
        extra += ",\"plane_round_trip_ms\":" + std::to_string(median(stats.round_trip_ms));
        extra += ",\"kernels_ms\":" + std::to_string(median(stats.kernels_ms));
      }
      rows.push_back({"crf", variant, r == &reference ? "reference" : "vulkan", ms, pixels, 0.0, extra});
    }
  }
  return rows;
}

}  // namespace matchboost::tools
