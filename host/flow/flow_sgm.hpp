#pragma once
// Semi-global matching for optical flow: the cost the flow is decided on (the learned
// volume fused with census, host/flow/flow_census.hpp) aggregated along 8 paths over the
// grid of candidate vectors, the recurrence of stereo's SGM with a two-dimensional label
// distance (kernels_ref/sgm.hpp sgm_aggregate_grid): a vector one grid step from the
// predecessor's, in either component or both, costs P1, any other P2. Winner-take-all and
// inverse matching then read the aggregated volume.
#include "kernels_ref/sgm.hpp"
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <span>
#include <vector>

namespace matchboost {

struct FlowSgmParams {
  // On the 0..254 scale of sgm_cost_bytes. On the four Middlebury flow training sequences
  // 20/240 gave the lowest end-point error of the flow fused with DIS of 10/120, 20/240
  // and 40/480 (docs/models.md).
  SgmParams penalties{20, 240};
};

// `cost`: pixels x candidates of the first frame (lower is better, NaN where the vector
// leaves the second frame), `candidates` a square grid (flow_candidates). Normalised
// (normalise_cost), mapped to SGM's bytes, aggregated on the fast CPU path over
// `first_bgr`'s intensities; returned as floats, NaN where `cost` is NaN.
// std::invalid_argument for sizes that disagree or candidates that form no square grid.
std::vector<float> flow_sgm_cost(std::span<const float> cost, const cv::Mat& first_bgr,
                                 std::span<const CandidateOffset> candidates, const FlowSgmParams& params);

}  // namespace matchboost
