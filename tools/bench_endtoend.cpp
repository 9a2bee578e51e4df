#include "host/model/random_model.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/matcher.hpp"
#include "tools/bench_stages.hpp"

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace matchboost::tools {

namespace {

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Bit for bit (NaN where a candidate leaves the image compares equal to NaN); memcmp
// only on non-empty data (it is undefined on an empty vector's null data()).
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

}  // namespace

std::vector<BenchRow> bench_end_to_end(const cv::Mat& left, const cv::Mat& right, const StackConfig& config,
                                       const EndToEndBenchOptions& options) {
  model::RandomModelParams params;
  params.stumps = options.stumps;
  const model::Model m = model::random_model({config.codebooks.begin(), config.codebooks.end()}, params);
  const std::vector<CandidateOffset> candidates = stereo_candidates(0, options.disparities - 1);
  const long long pixels = static_cast<long long>(left.cols) * left.rows;
  const double pixel_candidates = static_cast<double>(pixels) * options.disparities;
  const std::string variant = std::to_string(options.disparities) + " d x " + std::to_string(options.stumps) + " stumps";

  std::vector<BenchRow> rows;
  std::vector<float> reference;
  bool reference_ran = false;
  for (const ComputePath path : options.paths) {
    const Matcher matcher(m, {path, options.device, options.validation});  // set-up not timed
    const auto t0 = std::chrono::steady_clock::now();
    const PreparedPair pair = matcher.prepare(left, right);
    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<float> cost = matcher.cost_volume(pair, candidates);
    const auto t2 = std::chrono::steady_clock::now();
    const cv::Mat disparity = winner_take_all({left.cols, left.rows, options.disparities, 0, cost});
    const auto t3 = std::chrono::steady_clock::now();
    if (disparity.size() != left.size()) throw std::logic_error("end to end: the disparity has the wrong size");
    if (const auto messages = matcher.take_validation_messages(); !messages.empty())
      throw std::runtime_error("end to end: " + std::to_string(messages.size()) +
                               " Vulkan validation message(s); first: " + messages.front());

    if (path == ComputePath::reference) {
      reference = cost;
      reference_ran = true;
    }
    if (path == ComputePath::cpu && reference_ran && !same_bits(cost, reference))
      throw std::runtime_error("end to end: the fast CPU volume differs from the reference");
    if (path == ComputePath::vulkan) {
      // The device's soft assignments may differ from the CPU's at near-ties, so its volume
      // is checked against the reference on its own integral images.
      const PreparedPair on_cpu{RepresentationStack::from_integrals(pair.first),
                                RepresentationStack::from_integrals(pair.second), 0.0};
      const Matcher on_cpu_matcher(m, {ComputePath::cpu, "", false});
      if (!same_bits(cost, on_cpu_matcher.cost_volume(on_cpu, candidates)))
        throw std::runtime_error("end to end: the Vulkan volume differs from the reference on its integral images");
    }
    const double features_ms = ms_between(t0, t1), volume_ms = ms_between(t1, t2), wta_ms = ms_between(t2, t3);
    const std::string extra = "\"width\":" + std::to_string(left.cols) + ",\"height\":" + std::to_string(left.rows) +
                              ",\"candidates\":" + std::to_string(options.disparities) +
                              ",\"stumps\":" + std::to_string(options.stumps) +
                              ",\"features_ms\":" + std::to_string(features_ms) +
                              ",\"volume_ms\":" + std::to_string(volume_ms) + ",\"wta_ms\":" + std::to_string(wta_ms);
    rows.push_back({"endtoend", variant, compute_path_name(path), ms_between(t0, t3), pixels, 0.0, extra,
                    pixel_candidates, pixel_candidates * options.stumps});
  }
  return rows;
}

}  // namespace matchboost::tools
