#include "host/crf/flow_crf.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/match_pair.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/matcher.hpp"
#include "tools/bench_stages.hpp"

#include <chrono>
#include <cstdio>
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

// The device's soft assignments may differ from the CPU's at near-ties, so a Vulkan
// volume is checked against the fast CPU path (itself bit for bit the reference) on the
// device's own integral images.
void check_device_volume(const model::Model& m, const PreparedPair& pair, std::span<const CandidateOffset> candidates,
                         const std::vector<float>& cost, const std::string& bench) {
  const PreparedPair on_cpu{RepresentationStack::from_integrals(pair.first), RepresentationStack::from_integrals(pair.second),
                            0.0};
  const Matcher on_cpu_matcher(m, {ComputePath::cpu, "", false});
  if (!same_bits(cost, on_cpu_matcher.cost_volume(on_cpu, candidates)))
    throw std::runtime_error(bench + ": the Vulkan volume differs from the reference on its integral images");
}

void check_no_validation_messages(const Matcher& matcher, const std::string& bench) {
  if (const auto messages = matcher.take_validation_messages(); !messages.empty())
    throw std::runtime_error(bench + ": " + std::to_string(messages.size()) +
                             " Vulkan validation message(s); first: " + messages.front());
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
    check_no_validation_messages(matcher, "end to end");

    if (path == ComputePath::reference) {
      reference = cost;
      reference_ran = true;
    }
    if (path == ComputePath::cpu && reference_ran && !same_bits(cost, reference))
      throw std::runtime_error("end to end: the fast CPU volume differs from the reference");
    if (path == ComputePath::vulkan) check_device_volume(m, pair, candidates, cost, "end to end");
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

std::vector<BenchRow> bench_flow_end_to_end(const cv::Mat& first, const cv::Mat& second,
                                            const FlowEndToEndBenchOptions& options) {
  const model::Model m = model::load_model(options.model_path);
  const MatchSpec spec = flow_spec(options.flow_range, 1);
  Regularisation regularisation = default_regularisation(Task::flow);
  if (options.crf) regularisation.crf = flow_crf_defaults();
  const long long pixels = static_cast<long long>(first.cols) * first.rows;
  char variant[96];
  std::snprintf(variant, sizeof variant, "%dx%d, %zu stumps, scale %g, range %d%s", first.cols, first.rows,
                m.stumps.size(), options.scale, options.flow_range, options.crf ? ", CRF" : "");

  std::vector<BenchRow> rows;
  for (const ComputePath path : options.paths) {
    const Matcher matcher(m, {path, options.device, options.validation});  // set-up not timed
    const auto t0 = std::chrono::steady_clock::now();
    const MatchFrames frames = frames_for_matching(first, second, options.scale);
    const auto t1 = std::chrono::steady_clock::now();
    const PreparedPair pair = matcher.prepare(frames.first, frames.second);
    const auto t2 = std::chrono::steady_clock::now();
    std::vector<float> cost = matcher.cost_volume(pair, spec.candidates);
    const auto t3 = std::chrono::steady_clock::now();
    if (path == ComputePath::vulkan) check_device_volume(m, pair, spec.candidates, cost, "flow end to end");
    const auto t4 = std::chrono::steady_clock::now();
    const MatchResult r = derive_match_result(spec, std::move(cost), frames.first, frames.second, regularisation,
                                              matcher.context(), frames.as_read);
    const auto t5 = std::chrono::steady_clock::now();
    if (r.refined_flow.size() != first.size()) throw std::logic_error("flow end to end: the flow is not at the frames' size");
    check_no_validation_messages(matcher, "flow end to end");

    const double derive_ms = ms_between(t4, t5);
    const double decisions_ms =
        derive_ms - r.fusion_ms - r.sgm_ms - r.crf_ms - r.refine_ms - r.dis_ms - r.proposal_fusion_ms;
    const std::string extra =
        "\"width\":" + std::to_string(first.cols) + ",\"height\":" + std::to_string(first.rows) +
        ",\"matched_width\":" + std::to_string(r.width) + ",\"matched_height\":" + std::to_string(r.height) +
        ",\"candidates\":" + std::to_string(spec.candidates.size()) + ",\"stumps\":" + std::to_string(m.stumps.size()) +
        ",\"resize_ms\":" + std::to_string(ms_between(t0, t1)) + ",\"features_ms\":" + std::to_string(ms_between(t1, t2)) +
        ",\"volume_ms\":" + std::to_string(ms_between(t2, t3)) + ",\"fusion_ms\":" + std::to_string(r.fusion_ms) +
        ",\"sgm_ms\":" + std::to_string(r.sgm_ms) +
        ",\"decisions_ms\":" + std::to_string(decisions_ms) + ",\"crf_ms\":" + std::to_string(r.crf_ms) +
        ",\"refine_ms\":" + std::to_string(r.refine_ms) + ",\"dis_ms\":" + std::to_string(r.dis_ms) +
        ",\"dis_fusion_ms\":" + std::to_string(r.proposal_fusion_ms);
    const double pixel_candidates = static_cast<double>(r.width) * r.height * static_cast<double>(spec.candidates.size());
    // The check of the device's volume (t3 .. t4) is not the pipeline's time.
    rows.push_back({"flow_endtoend", variant, compute_path_name(path), ms_between(t0, t3) + derive_ms, pixels, 0.0, extra,
                    pixel_candidates, pixel_candidates * static_cast<double>(m.stumps.size())});
  }
  return rows;
}

}  // namespace matchboost::tools
