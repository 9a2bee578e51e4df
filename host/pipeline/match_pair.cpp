#include "host/pipeline/match_pair.hpp"

#include "host/crf/change_crf.hpp"
#include "host/crf/flow_crf.hpp"
#include "host/datasets/scaling.hpp"
#include "host/evaluation/baselines.hpp"
#include "host/io/preview.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/volume_decisions.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

namespace matchboost {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

CrfOutcome outcome_of(const MeanFieldResult& mean_field, const vk::Context* device) {
  CrfOutcome outcome;
  outcome.iterations = mean_field.iterations;
  outcome.iteration_ms = mean_field.iteration_ms;
  outcome.on_device = device != nullptr;
  return outcome;
}

void derive_stereo(MatchResult& r, const cv::Mat& first, const cv::Mat& second, const Regularisation& regularisation,
                   const vk::Context* device) {
  const StereoVolume volume{r.width, r.height, r.spec.d_max - r.spec.d_min + 1, r.spec.d_min, r.cost};
  r.disparity = winner_take_all(volume);
  r.valid = inverse_match_valid(volume);
  if (!regularisation.crf) return;
  const auto start = std::chrono::steady_clock::now();
  const StereoCrfResult left = regularise_stereo(volume, first, r.valid, *regularisation.crf, device);
  r.crf = outcome_of(left.mean_field, device);
  r.crf->disparity = left.disparity;
  r.crf->confidence = left.confidence;
  if (regularisation.left_right_check)
    r.crf->left_right_checked =
        consistent_disparity(left.disparity, regularise_stereo_right_view(volume, second, *regularisation.crf, device));
  r.crf_ms = ms_since(start);
}

void derive_sgm(MatchResult& r, const cv::Mat& first, const cv::Mat& second, const FusedSgmParams& params,
                const vk::Context* device) {
  const auto start = std::chrono::steady_clock::now();
  r.sgm_disparity =
      fused_sgm_disparity(r.cost, first, second, r.spec.d_min, r.spec.d_max - r.spec.d_min + 1, params, device);
  r.sgm_on_device = device != nullptr;
  r.sgm_learned_share = params.learned_share;
  r.sgm_ms = ms_since(start);
}

void derive_flow(MatchResult& r, const cv::Mat& first, const cv::Mat& second, const Regularisation& regularisation,
                 const vk::Context* device, const FramesAsRead& as_read) {
  std::vector<float> with_census;
  if (regularisation.census_fusion) {
    const auto start = std::chrono::steady_clock::now();
    with_census = fuse_flow_census(r.cost, first, second, r.spec.candidates, *regularisation.census_fusion);
    r.fusion_ms = ms_since(start);
  }
  const std::span<const float> cost = regularisation.census_fusion ? std::span<const float>(with_census) : r.cost;
  std::vector<float> aggregated;
  if (regularisation.flow_sgm) {
    const auto start = std::chrono::steady_clock::now();
    aggregated = flow_sgm_cost(cost, first, r.spec.candidates, *regularisation.flow_sgm);
    r.sgm_ms = ms_since(start);
    r.flow_decided_after_sgm = true;
  }
  const std::span<const float> decided = regularisation.flow_sgm ? std::span<const float>(aggregated) : cost;
  r.flow = flow_winner_take_all(decided, r.width, r.height, r.spec.candidates);
  r.valid = flow_inverse_match_valid(decided, r.width, r.height, r.spec.candidates);
  if (regularisation.crf) {
    const auto start = std::chrono::steady_clock::now();
    const FlowCrfResult regularised = regularise_flow(cost, first, r.spec.candidates, r.valid, *regularisation.crf, device);
    r.crf = outcome_of(regularised.mean_field, device);
    r.crf->flow = regularised.flow;
    r.crf_ms = ms_since(start);
  }
  if (!regularisation.refine) return;
  const auto start = std::chrono::steady_clock::now();
  const bool resized = !as_read.first.empty();
  const cv::Mat& first_as_read = resized ? as_read.first : first;
  const cv::Mat& second_as_read = resized ? as_read.second : second;
  r.refined_flow = refine_flow(r.crf ? r.crf->flow : r.flow, r.valid, first_as_read, second_as_read, *regularisation.refine);
  r.refine_ms = ms_since(start);
  if (!regularisation.dis_fusion) return;
  const auto dis_start = std::chrono::steady_clock::now();
  r.dis_flow = evaluation::dis_flow(first_as_read, second_as_read, evaluation::DisPreset::medium);
  r.dis_ms = ms_since(dis_start);
  const auto fusion_start = std::chrono::steady_clock::now();
  const cv::Mat proposals[] = {r.refined_flow, r.dis_flow};
  FusedFlow with_dis = fuse_flow_proposals(first_as_read, second_as_read, proposals, *regularisation.dis_fusion);
  r.fused_flow = std::move(with_dis.flow);
  r.fusion_choice = std::move(with_dis.choice);
  r.proposal_fusion_ms = ms_since(fusion_start);
}

void derive_change(MatchResult& r, const cv::Mat& second, const Regularisation& regularisation, const vk::Context* device) {
  r.change = change_probability(r.cost, r.width, r.height);
  if (regularisation.crf) {
    const auto start = std::chrono::steady_clock::now();
    const ChangeCrfResult regularised = regularise_change(r.change, second, *regularisation.crf, device);
    r.crf = outcome_of(regularised.mean_field, device);
    r.crf->change = regularised.change;
    r.crf_ms = ms_since(start);
  }
  // The preview shows the last change map computed.
  r.change_overlay = io::overlay_change(second, r.crf ? r.crf->change : r.change);
}

// "; CRF (vulkan): 5 mean-field iterations in 800 ms (the first 320, then 120 each)".
// The first iteration is timed apart: it also faults in the lattice's buffers, which on
// a large image can cost several later iterations.
std::string crf_summary(const CrfOutcome& crf) {
  double later_ms = 0.0;
  for (std::size_t i = 1; i < crf.iteration_ms.size(); ++i) later_ms += crf.iteration_ms[i];
  const double first_ms = crf.iteration_ms.empty() ? 0.0 : crf.iteration_ms.front();
  char text[96], later[64] = "";
  std::snprintf(text, sizeof text, "; CRF (%s): %d mean-field iterations in %.0f ms",
                crf.on_device ? "vulkan" : "CPU reference", crf.iterations, first_ms + later_ms);
  if (crf.iteration_ms.size() > 1)
    std::snprintf(later, sizeof later, " (the first %.0f, then %.0f each)", first_ms,
                  later_ms / static_cast<double>(crf.iteration_ms.size() - 1));
  return std::string(text) + later;
}

double percent_nonzero(const cv::Mat& m) { return 100.0 * cv::countNonZero(m) / static_cast<double>(m.total()); }

}  // namespace

Regularisation default_regularisation(Task task) {
  Regularisation r;
  if (task == Task::stereo) {
    r.crf = CrfParams{};
    r.sgm = FusedSgmParams{};
  } else if (task == Task::flow) {
    r.refine = FlowRefinementParams{};
    r.census_fusion = FlowCensusFusion{};
    r.flow_sgm = FlowSgmParams{};
    r.dis_fusion = FlowProposalFusion{};
  }
  return r;
}

std::string MatchResult::summary() const {
  char text[160];
  if (spec.task == Task::change) {
    cv::Mat change8;
    change.convertTo(change8, CV_8UC1, 255.0);  // as change.png holds it
    std::string line = std::to_string(cv::countNonZero(cv::Mat(change8 > 127))) + " pixels more likely changed than not";
    if (crf)
      line += ", " + std::to_string(cv::countNonZero(cv::Mat(crf->change > 0.5f))) + " after the CRF" + crf_summary(*crf);
    return line;
  }
  std::snprintf(text, sizeof text, "%s%.1f%% of pixels pass inverse matching",
                spec.task != Task::flow ? "" : flow_decided_after_sgm ? "winner-take-all flow after SGM, " : "winner-take-all flow, ",
                percent_nonzero(valid));
  std::string line = text;
  if (flow_decided_after_sgm) {
    std::snprintf(text, sizeof text, "; SGM over the candidate grid (cpu) in %.0f ms", sgm_ms);
    line += text;
  }
  if (!sgm_disparity.empty()) {
    std::snprintf(text, sizeof text, "; SGM (%s, %s, %.0f ms): %.1f%% pass its left-right check",
                  sgm_learned_share < 1.0f ? "fused with census" : "learned cost alone", sgm_on_device ? "vulkan" : "cpu",
                  sgm_ms, percent_nonzero(sgm_disparity == sgm_disparity));
    line += text;
  }
  if (!refined_flow.empty()) {
    std::snprintf(text, sizeof text, "; refined to %dx%d in %.0f ms", refined_flow.cols, refined_flow.rows, refine_ms);
    line += text;
  }
  if (!fused_flow.empty()) {
    std::snprintf(text, sizeof text, "; fused with DIS (%.0f ms), which %.1f%% of pixels took, in %.0f ms", dis_ms,
                  percent_nonzero(fusion_choice), proposal_fusion_ms);
    line += text;
  }
  if (!crf) return line;
  line += crf_summary(*crf);
  if (!crf->left_right_checked.empty()) {
    const cv::Mat& checked = crf->left_right_checked;
    std::snprintf(text, sizeof text, "; %.1f%% of the CRF's disparities confirmed by the right view's CRF",
                  percent_nonzero(checked == checked));
    line += text;
  }
  return line;
}

void check_regularisation(Task task, const Regularisation& regularisation) {
  if (regularisation.sgm && task != Task::stereo) throw std::invalid_argument("SGM of a fused cost is for stereo");
  if (regularisation.flow_sgm && task != Task::flow) throw std::invalid_argument("SGM over the candidate grid is for flow");
  if (regularisation.refine && task != Task::flow) throw std::invalid_argument("the refinement is of flow");
  if (regularisation.census_fusion && task != Task::flow) throw std::invalid_argument("census fusion is of flow's cost");
  if (regularisation.dis_fusion && (task != Task::flow || !regularisation.refine))
    throw std::invalid_argument("DIS fusion is of flow refined to full size: it needs flow and the refinement");
  if (regularisation.left_right_check && (!regularisation.crf || task != Task::stereo))
    throw std::invalid_argument("the left-right check is of stereo's CRF: it needs stereo and the CRF");
}

MatchResult derive_match_result(const MatchSpec& spec, std::vector<float> cost, const cv::Mat& first,
                                const cv::Mat& second, const Regularisation& regularisation,
                                const vk::Context* device, const FramesAsRead& as_read) {
  check_regularisation(spec.task, regularisation);
  if (as_read.first.empty() != as_read.second.empty() || as_read.first.size() != as_read.second.size() ||
      (!as_read.first.empty() && (as_read.first.cols < first.cols || as_read.first.rows < first.rows)))
    throw std::invalid_argument("the frames as read must be a pair of one size, at least the matched frames' size");
  MatchResult r;
  r.spec = spec;
  r.width = first.cols;
  r.height = first.rows;
  if (cost.size() != static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height) * spec.candidates.size())
    throw std::invalid_argument("the volume's size does not match the images and candidates");
  r.cost = std::move(cost);
  switch (spec.task) {
    case Task::stereo:
      derive_stereo(r, first, second, regularisation, device);
      if (regularisation.sgm) derive_sgm(r, first, second, *regularisation.sgm, device);
      break;
    case Task::flow: derive_flow(r, first, second, regularisation, device, as_read); break;
    case Task::change: derive_change(r, second, regularisation, device); break;
  }
  return r;
}

MatchFrames frames_for_matching(const cv::Mat& first, const cv::Mat& second, double scale) {
  const cv::Size size = datasets::scaled_size(first.size(), scale);
  if (size == first.size()) return {first, second, {}};
  return {datasets::resize_image(first, size), datasets::resize_image(second, size), {first, second}};
}

MatchResult match_pair(const Matcher& matcher, const cv::Mat& first, const cv::Mat& second, const MatchSpec& spec,
                       const Regularisation& regularisation, const BandProgress& progress,
                       const FramesAsRead& as_read) {
  MatchTimings timings;
  std::vector<float> cost = matcher.cost_volume(first, second, spec.candidates, progress, &timings);
  MatchResult r = derive_match_result(spec, std::move(cost), first, second, regularisation, matcher.context(), as_read);
  r.timings = timings;
  return r;
}

}  // namespace matchboost
