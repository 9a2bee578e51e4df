#pragma once
// Full-resolution optical flow from the learned coarse flow, as the paper proposes (its
// classifier's flow "could be used as an initialization" of a full-resolution method):
//
//  1. the coarse flow's pixels that fail inverse matching are filled from the valid ones
//     nearby of similar colour (fill_invalid_flow);
//  2. the flow is refined coarse to fine: at the coarse size, then at every octave of
//     the input up to its full size, the flow (upsampled, its components scaled) is the
//     start of OpenCV's variational refinement (cv::VariationalRefinement: brightness
//     and gradient constancy with a smoothness term, minimised by fixed-point
//     iterations of successive over-relaxation, the step DIS runs at each of its
//     scales) on the grey frames at that size.
//
// The refinement is local: it linearises the images around the current flow, so it
// recovers what the coarse flow's resolution loses, not a coarse flow that is wrong.
#include <opencv2/core.hpp>

namespace matchboost {

// The variational refinement's weights and iterations: DIS's (its MEDIUM preset) but
// for the smoothness weight and the iterations, chosen on the Middlebury flow training
// sequences (docs/models.md): DIS refines a flow its patch search has already brought
// close, where the learned flow starts farther off.
struct FlowRefinementParams {
  float alpha = 10.0f;  // smoothness
  float delta = 5.0f;   // brightness constancy
  float gamma = 10.0f;  // gradient constancy
  int fixed_point_iterations = 40;
  int sor_iterations = 5;
  float omega = 1.6f;  // over-relaxation
};

// `flow` (CV_32FC2) with every pixel where `valid` (CV_8UC1) is 0 replaced by the mean of
// the valid pixels in the smallest window around it (radius 2, 4, 8, ... px) that holds
// any, each weighted by its colour similarity in `image` (CV_8UC3 of the flow's size;
// Gaussian, σ 10 grey levels over the B, G, R distance) so that a hole takes the motion
// of its own surface. A flow without a valid pixel is returned as it is.
cv::Mat fill_invalid_flow(const cv::Mat& flow, const cv::Mat& valid, const cv::Mat& image);

// `flow` resized to `size` (bilinear), its components scaled by the size ratio.
cv::Mat resize_flow(const cv::Mat& flow, cv::Size size);

// The refined flow at the size of `first` and `second` (CV_8UC3 frames t and t+1) from
// `coarse` (CV_32FC2 at any size up to theirs, in its own pixels) and its validity
// (CV_8UC1 of its size, non-zero where valid; empty: every pixel). std::invalid_argument
// for types or sizes that disagree.
cv::Mat refine_flow(const cv::Mat& coarse, const cv::Mat& coarse_valid, const cv::Mat& first, const cv::Mat& second,
                    const FlowRefinementParams& params = {});

// One pass of the variational refinement at the flow's size: `flow` (CV_32FC2) refined in
// place between the CV_8UC1 grey frames of its size.
void refine_at_size(const cv::Mat& first_grey, const cv::Mat& second_grey, cv::Mat& flow,
                    const FlowRefinementParams& params);

}  // namespace matchboost
