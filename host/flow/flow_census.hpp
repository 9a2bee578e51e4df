#pragma once
// Census evidence for the learned flow: the Hamming cost of the census of both frames
// over the flow candidates, fused with the classifier's volume before the CRF, as stereo
// fuses census with the learned cost before SGM (host/sgm/sgm_stereo.hpp). The
// classifier's rectangles read cells and means; the census window reads each pixel's
// order against its neighbours, the fine evidence the stereo experiments found it lacks.
#include "kernels_ref/census.hpp"
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <span>
#include <vector>

namespace matchboost {

// cost[(y * width + x) * candidates + c]: the Hamming distance of the census of `first`
// at (x, y) and of `second` at (x + dx_c, y + dy_c), NaN where that leaves the frame (as
// the learned volume marks it). first, second: CV_8UC3 of one size.
std::vector<float> flow_census_cost(const cv::Mat& first, const cv::Mat& second,
                                    std::span<const CandidateOffset> candidates, const CensusWindow& window = {});

struct FlowCensusFusion {
  // 1: the learned cost alone; 0: census alone. 0.5 was the best of 1, 0.5, 0.25 and 0 on
  // the Middlebury flow training sequences (refined end-point error 0.612, 0.493, 0.498,
  // 0.538 with the CRF; docs/models.md).
  float learned_share = 0.5f;
  CensusWindow census;
};

// The learned volume (cost = -H, NaN outside) and the census volume, each normalised
// (normalise_cost), mixed by the learned share, and brought back to the learned cost's
// units (times its median minus its 1st percentile) so that the CRF's weight, chosen for
// the learned cost, keeps its balance against the unary. NaN where either is.
std::vector<float> fuse_flow_census(std::span<const float> learned, const cv::Mat& first, const cv::Mat& second,
                                    std::span<const CandidateOffset> candidates, const FlowCensusFusion& params);

}  // namespace matchboost
