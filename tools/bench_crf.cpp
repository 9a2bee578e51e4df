#include "host/crf/device_mean_field.hpp"
#include "host/crf/flow_crf.hpp"
#include "host/crf/marginal_agreement.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/volume_decisions.hpp"
#include "tools/bench_stages.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

namespace matchboost::tools {

namespace {

// cost(x, c) = sum of |first(x) - second(x + c)| over B, G, R, / 64 for each candidate
// offset c: a cheap real-image volume (NaN where x + c leaves the second image), so the
// marginals behave as on real data.
std::vector<float> absolute_difference_volume(const cv::Mat& first, const cv::Mat& second,
                                              std::span<const CandidateOffset> candidates) {
  std::vector<float> cost;
  cost.reserve(first.total() * candidates.size());
  for (int y = 0; y < first.rows; ++y)
    for (int x = 0; x < first.cols; ++x)
      for (const CandidateOffset& c : candidates) {
        const int x2 = x + c.dx, y2 = y + c.dy;
        if (x2 < 0 || x2 >= second.cols || y2 < 0 || y2 >= second.rows) {
          cost.push_back(NAN);
          continue;
        }
        const cv::Vec3b a = first.at<cv::Vec3b>(y, x), b = second.at<cv::Vec3b>(y2, x2);
        cost.push_back(static_cast<float>(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 64.0f);
      }
  return cost;
}

// The device check (tests/device_crf_test.cpp justifies the bounds): marginals within
// float rounding (kMarginalPixelBound) everywhere without planarity, the argmax the same but at
// near-ties. With planarity the device's marginals are compared with a reference run in
// lockstep, fed the planes the device run fitted: two independent runs fit their planes
// on argmax labels that differ at near-ties, and RANSAC spreads each such difference to
// the planes around it, more with every iteration (on the default Aloe crop 1.4 % of
// the pixels beyond the bound after 4 iterations, 2.2 % after 5, 4.8 % after 8). In
// lockstep only rounding differs, but the planar messages are float on the device and
// double in the reference, and the softmax amplifies that at a few pixels (14 of the
// 168 750 beyond the bound after 5 and after 8 iterations, at most 5e-5 and 9e-5): the
// bound holds but on kPlanarFraction of the pixels, and each argmax difference is a
// near-tie or one of them.
constexpr double kPlanarFraction = 0.01;

CrfParams timed_params(const CrfBenchOptions& options, bool planarity) {
  CrfParams params;
  params.iterations = options.iterations;
  params.convergence = 0.0f;  // time every iteration asked for
  params.planarity = planarity;
  return params;
}

BenchRow timed_row(const std::string& variant, const MeanFieldResult& result, bool device, long long pixels,
                   int labels, const std::string& device_extra) {
  const double ms = median(result.iteration_ms);
  const double rate = static_cast<double>(pixels) * labels / (ms * 1e-3);
  std::string extra = "\"labels\":" + std::to_string(labels) + ",\"iterations\":" + std::to_string(result.iterations) +
                      ",\"ms_per_iteration\":" + std::to_string(ms) + ",\"pixel_labels_per_s\":" + std::to_string(rate);
  if (device) {
    extra += ',';  // appended separately: GCC 12's -Wrestrict false positive on "," + std::string
    extra += device_extra;
  }
  return {"crf", variant, device ? "vulkan" : "reference", ms, pixels, 0.0, extra};
}

// The flow CRF over the (2 range + 1)² candidate vectors between the two frames
// (a label grid: host/crf/flow_crf.hpp), reference and device.
std::vector<BenchRow> bench_flow_crf(const vk::Context& context, const cv::Mat& first, const cv::Mat& second,
                                     const CrfBenchOptions& options) {
  const std::vector<CandidateOffset> candidates = flow_candidates(options.flow_range, 1);
  check_candidates_fit(candidates, first.cols, first.rows);
  const std::vector<float> cost = absolute_difference_volume(first, second, candidates);
  const CrfParams params = timed_params(options, false);
  const cv::Mat valid = flow_inverse_match_valid(cost, first.cols, first.rows, candidates);
  const MeanFieldResult reference = regularise_flow(cost, first, candidates, valid, params).mean_field;
  const MeanFieldResult device = regularise_flow(cost, first, candidates, valid, params, &context).mean_field;
  const auto labels = static_cast<int>(candidates.size());
  const std::string variant = std::to_string(labels) + " labels flow grid";
  const MarginalAgreement agreement = compare_marginals(reference.q, device.q, labels, kMarginalTieGap, kMarginalPixelBound);
  if (!agreement.acceptable(0.0))
    throw std::runtime_error("crf (" + variant + "): the Vulkan marginals differ from the reference: " + agreement.describe());
  const long long pixels = static_cast<long long>(first.cols) * first.rows;
  return {timed_row(variant, reference, false, pixels, labels, ""),
          timed_row(variant, device, true, pixels, labels, agreement.json())};
}

}  // namespace

std::vector<BenchRow> bench_crf(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                const CrfBenchOptions& options) {
  const std::vector<float> cost = absolute_difference_volume(left, right, stereo_candidates(0, options.labels - 1));
  const StereoVolume volume{left.cols, left.rows, options.labels, 0, cost};
  const cv::Mat valid = inverse_match_valid(volume);
  const long long pixels = static_cast<long long>(left.cols) * left.rows;
  std::vector<BenchRow> rows;
  for (const bool planarity : {false, true}) {
    const CrfParams params = timed_params(options, planarity);
    const std::string variant = std::to_string(options.labels) + (planarity ? " labels planarity" : " labels flat");
    const MeanFieldResult reference = regularise_stereo(volume, left, valid, params).mean_field;
    // The device directly (as regularise_stereo runs it), for the stats of what stays on
    // the CPU, with the planes it fits kept for the lockstep reference.
    const std::vector<float> colour = crf_colour(left);
    const CrfImage image{left.cols, left.rows, colour};
    const std::vector<float> unary = stereo_unary(volume, valid);
    PlaneRecording device_planes;
    DeviceMeanField device_mean_field(context, image, options.labels, params);
    const MeanFieldResult device = device_mean_field.run(unary, device_planes.record(ransac_plane_fit(image, params)));
    const DeviceMeanField::Stats& stats = device_mean_field.stats();
    MeanFieldResult lockstep;
    if (planarity)
      lockstep = mean_field(image, unary, options.labels, params, MessagePassing::lattice, device_planes.replay());
    const MeanFieldResult& expected = planarity ? lockstep : reference;
    const MarginalAgreement agreement = compare_marginals(expected.q, device.q, options.labels, kMarginalTieGap, kMarginalPixelBound);
    if (!agreement.acceptable(planarity ? kPlanarFraction : 0.0))
      throw std::runtime_error("crf (" + variant + "): the Vulkan marginals differ from the reference: " + agreement.describe());
    const std::string device_extra = agreement.json() + ",\"cpu_plane_fit_ms\":" + std::to_string(median(stats.planes_ms)) +
                                     ",\"plane_round_trip_ms\":" + std::to_string(median(stats.round_trip_ms)) +
                                     ",\"kernels_ms\":" + std::to_string(median(stats.kernels_ms));
    rows.push_back(timed_row(variant, reference, false, pixels, options.labels, ""));
    rows.push_back(timed_row(variant, device, true, pixels, options.labels, device_extra));
  }
  if (options.flow_range > 0) {
    const cv::Rect flow_crop({0, 0}, options.flow_size);
    for (BenchRow& row : bench_flow_crf(context, left(flow_crop).clone(), right(flow_crop).clone(), options))
      rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace matchboost::tools
