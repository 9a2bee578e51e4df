#pragma once
// From flow and change cost volumes (Matcher::cost_volume) to answers. Stereo has its
// own, with inverse matching: host/pipeline/disparity.hpp.
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <span>

namespace matchboost {

// Per pixel the candidate of least finite cost (ties: the earlier candidate) as a flow
// vector (dx, dy); CV_32FC2, NaN where no candidate is valid. On flow_candidates' grid
// each component is refined by the parabola through the winner and its two neighbours
// along that grid axis (host/pipeline/sub_pixel.hpp), where both exist: within half a step.
cv::Mat flow_winner_take_all(std::span<const float> cost, int width, int height,
                             std::span<const CandidateOffset> candidates);

// Inverse matching for flow without a second volume, as stereo's inverse_match_valid: the
// second frame's best match for its pixel x2 is the candidate c of least finite cost over
// (x2 - c, c) of the same volume (ties: the earlier candidate). A first-frame pixel is
// valid when its winner c lands on a pixel x2 = x1 + c of the second frame whose best
// match is within `tolerance` grid steps of c in each component. `candidates`: a
// flow_candidates grid (std::invalid_argument otherwise). CV_8UC1, 255 valid, 0 invalid.
cv::Mat flow_inverse_match_valid(std::span<const float> cost, int width, int height,
                                 std::span<const CandidateOffset> candidates, int tolerance = 1);

// Change probability from a one-candidate volume (cost = -H): boosting's response
// approximates half the log-odds of a match (Friedman et al. 2000), so
// P(change) = 1 / (1 + exp(2 H)). CV_32FC1 in [0, 1].
cv::Mat change_probability(std::span<const float> cost, int width, int height);

}  // namespace matchboost
