#pragma once
// Fusing flow proposals (a "fusion move" taken pixel by pixel): of several dense flows of
// the same pair, each pixel keeps the vector whose warp of the second frame onto the
// first matches best over a window around it, and the fused flow is refined once more.
//
// matchboost fuses its own refined flow with OpenCV's DIS (MEDIUM) flow: the learned flow
// is the better one on the fine structure of small motions, DIS on fast, large and
// blurred motions that the quarter-size classifier misses (docs/models.md), and the
// warping error tells them apart where the truth is unknown.
#include "host/flow/flow_refinement.hpp"

#include <opencv2/core.hpp>

#include <span>

namespace matchboost {

struct FlowProposalFusion {
  // The warping error: |I1(x) - I2(x + f(x))| of the grey frames plus gradient_weight
  // times the same of their Sobel x and y derivatives, summed over the
  // (2 window_radius + 1)^2 window around each pixel.
  int window_radius = 4;
  float gradient_weight = 0.25f;
  int median = 5;  // side of the median filter over the chosen proposals' indices (odd; 1: none)
  // The last refinement, from the fused flow: DIS MEDIUM's own weights and iterations (the
  // fused flow, like DIS's, starts within a fraction of a pixel).
  FlowRefinementParams refinement{20.0f, 5.0f, 10.0f, 5, 5, 1.6f};
};

struct FusedFlow {
  cv::Mat flow;    // CV_32FC2, refined
  cv::Mat choice;  // CV_8UC1: the index of the proposal each pixel took (before the refinement)
};

// The windowed warping error of `flow` (CV_32FC2) between the CV_8UC3 frames `first` and
// `second` of its size: CV_32FC1, as FlowProposalFusion defines it (the second frame
// sampled bilinearly, its border replicated).
cv::Mat windowed_warp_error(const cv::Mat& first, const cv::Mat& second, const cv::Mat& flow,
                            const FlowProposalFusion& params = {});

// Each pixel's proposal of least windowed warping error (the first of equals), the index
// map median-filtered, then the fused flow refined at the frames' size. proposals: 1 to
// 255 CV_32FC2 flows of the frames' size. std::invalid_argument for sizes or types that
// disagree, or parameters out of range.
FusedFlow fuse_flow_proposals(const cv::Mat& first, const cv::Mat& second, std::span<const cv::Mat> proposals,
                              const FlowProposalFusion& params = {});

}  // namespace matchboost
