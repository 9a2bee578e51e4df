#pragma once
// The paper's regularisation of a stereo cost volume: the fully connected CRF with local
// planarity (kernels_ref/mean_field.hpp) over the disparities of the volume, with the
// unary from the classifier and the kernels on the left image's colours.

#include "host/pipeline/disparity.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/mean_field.hpp"

#include <opencv2/core.hpp>

#include <span>
#include <string>
#include <vector>

namespace matchboost {

// Unary energy per unit of cost. cost = -H and boosting's H approximates half the
// log-odds of a match (Friedman et al. 2000), so P(match) ∝ exp(2 H) = exp(-2 cost).
inline constexpr float kUnaryPerCost = 2.0f;

// Unary energies from a cost volume (pixels x labels, label fastest): kUnaryPerCost x
// cost, and +inf where the cost is not finite (a candidate off the second image). With a
// mask `keep` (CV_8UC1, one entry per pixel; a view into a larger image will do), every
// candidate of a pixel where it is 0, finite or not, gets 0 instead: that pixel
// contributes no unary.
std::vector<float> unary_from_cost(std::span<const float> cost, std::size_t labels, const cv::Mat& keep = {});

// Unary energies, pixels x disparities: kUnaryPerCost x cost where the pixel passes
// inverse matching (valid != 0), candidates outside the right image (NaN cost) excluded
// (+inf); 0 for every candidate of a pixel that fails it (the paper: its classifier
// responses are ignored), those outside the right image included. A pixel near the left
// edge whose match has left the right view fails inverse matching, and its true
// disparity is one of those candidates: without the exclusion the CRF can give it the
// disparity of the surface around it (on Aloe, bad-2 19.3 -> 15.9 %, docs/models.md).
// valid: CV_8UC1 of the volume's size.
std::vector<float> stereo_unary(const StereoVolume& volume, const cv::Mat& valid);

// B, G, R of a CV_8UC3 image as floats, pixels x 3: the CRF's appearance feature.
std::vector<float> crf_colour(const cv::Mat& bgr);

// The marginals as a cost volume, -log Q (NaN where Q = 0), so that the unary's decision
// rules (winner_take_all, flow_winner_take_all) apply to the CRF's result.
std::vector<float> marginals_as_cost(std::span<const float> q);

struct StereoCrfResult {
  MeanFieldResult mean_field;  // marginals (pixels x disparities), iterations, timings
  cv::Mat disparity;           // CV_32FC1: winner-take-all on -log Q with sub-pixel refinement
  cv::Mat confidence;          // CV_32FC1 in [0, 1]: 1 - entropy(Q) / log(disparities)
};

// Mean field on `device` (host/crf/device_mean_field.hpp) or, when it is null, on the
// CPU reference. Throws std::invalid_argument when the image or mask does not match the
// volume.
StereoCrfResult regularise_stereo(const StereoVolume& volume, const cv::Mat& left_bgr, const cv::Mat& valid,
                                  const CrfParams& params, const vk::Context* device = nullptr);

// The same regularisation seen from the right image, for the CRF's left-right check: the
// CRF of mirrored_right_view(volume), with the kernels on the right image's colours and
// that view's own inverse-matching mask, its disparity mirrored back into the right
// image's coordinates (CV_32FC1). consistent_disparity(left result, this) keeps the left
// disparities it confirms.
cv::Mat regularise_stereo_right_view(const StereoVolume& volume, const cv::Mat& right_bgr, const CrfParams& params,
                                     const vk::Context* device = nullptr);

}  // namespace matchboost
