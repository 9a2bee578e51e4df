#pragma once
// The fully connected CRF over an optical-flow cost volume: the labels are the flow
// candidates, a square grid of vectors (host/pipeline/matcher.hpp flow_candidates), with the
// Gaussian compatibility of their distance on that grid (CrfParams::label_columns) and
// no local planes; the kernels on the first frame's colours. As for stereo, a pixel that
// fails inverse matching (host/pipeline/volume_decisions.hpp flow_inverse_match_valid) contributes
// no unary, on any candidate.

#include "host/crf/stereo_crf.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/mean_field.hpp"
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <span>

namespace matchboost {

struct FlowCrfResult {
  MeanFieldResult mean_field;  // marginals (pixels x candidates)
  cv::Mat flow;                // CV_32FC2: the candidate of largest marginal
};

// `cost`: pixels x candidates (cost = -H, NaN outside the second frame), `candidates`
// from flow_candidates (steps x steps, x fastest), `valid`: CV_8UC1 of the frame's size,
// 0 where the pixel keeps no unary. σ_pln is in grid steps. On `device`, or the CPU
// reference when it is null. std::invalid_argument for sizes that disagree, candidates
// that are no square grid, or planarity on.
// The flow CRF's parameters by default: CrfParams' with the weight 64 (on the flow
// training pairs the end-point error fell with the weight up to 64, docs/models.md); the
// label grid is set by regularise_flow from the candidates.
CrfParams flow_crf_defaults();

FlowCrfResult regularise_flow(std::span<const float> cost, const cv::Mat& first_bgr,
                              std::span<const CandidateOffset> candidates, const cv::Mat& valid,
                              const CrfParams& params, const vk::Context* device = nullptr);

}  // namespace matchboost
