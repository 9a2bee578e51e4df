#pragma once
// The library's call for one pair: two images (or a volume already computed from them)
// to everything matchboost derives, in memory. Writing files is a separate step
// (host/pipeline/pair_outputs.hpp), so a program embedding matchboost gets the volume,
// the disparity or flow, its validity and the regularised result from one call:
//
//   const Matcher matcher(model::load_model("assets/stereo-middlebury2006.mbmodel"),
//                         matcher_options(choose_compute_path({})));
//   const MatchResult r = match_pair(matcher, left, right, stereo_spec(0, 63), {stereo_crf_defaults()});
//   // r.cost, r.disparity, r.valid, r.crf.disparity, r.crf.confidence
#include "host/flow/flow_census.hpp"
#include "host/flow/flow_proposals.hpp"
#include "host/flow/flow_refinement.hpp"
#include "host/flow/flow_sgm.hpp"
#include "host/pipeline/match_spec.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "kernels_ref/mean_field.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace matchboost {

// How the volume is regularised: by the fully connected CRF, by semi-global matching on
// the learned cost fused with census (stereo), both, or not at all.
struct Regularisation {
  std::optional<CrfParams> crf;
  // Stereo with a CRF: also regularise the right view and keep the left disparities it
  // confirms within 1 px (twice the CRF's time).
  bool left_right_check = false;
  std::optional<FusedSgmParams> sgm;  // stereo; on the CPU on every path
  // Flow: the regularised (else winner-take-all) flow refined to the frames' size as read
  // (host/flow/flow_refinement.hpp).
  std::optional<FlowRefinementParams> refine;
  // Flow: the learned cost fused with census (host/flow/flow_census.hpp) before the
  // winner-take-all, inverse matching and the CRF; the volume kept is the learned one.
  std::optional<FlowCensusFusion> census_fusion;
  // Flow: that cost aggregated by semi-global matching over the grid of candidate vectors
  // (host/flow/flow_sgm.hpp) before the winner-take-all and inverse matching; the CRF
  // still reads the cost before it.
  std::optional<FlowSgmParams> flow_sgm;
  // Flow with the refinement: the refined flow fused, pixel by pixel, with OpenCV's DIS
  // (MEDIUM) flow of the frames as read, then refined once more
  // (host/flow/flow_proposals.hpp).
  std::optional<FlowProposalFusion> dis_fusion;
};

// What a mode gets when the user says nothing, for every command and the library alike:
// stereo the CRF (CrfParams' defaults: on the evaluation pairs it halves the unary's bad-2
// rate, docs/models.md) and the fused SGM (FusedSgmParams' defaults: on those pairs half
// the CRF's bad-2 rate and below StereoSGBM's on each); flow none, though its CRF takes a third off the end-point error,
// because its labels are the whole grid of vectors: (2 range + 1)^2 floats per pixel
// for the marginals alone (1.9 GB for a Sintel frame at range 16), so it is asked for
// (flow_crf_defaults), the learned cost fused with census (FlowCensusFusion's defaults: on
// the Middlebury flow training sequences it takes a fifth off the refined flow's
// end-point error, docs/models.md), and the refinement to full resolution
// (FlowRefinementParams' defaults), which is what users of flow want: a flow at the size
// of their frames, then fused there with DIS's (FlowProposalFusion's defaults: below DIS
// and the learned flow alone on every flow evaluation pair); change none, its two-label
// CRF (change_crf_defaults) when asked.
Regularisation default_regularisation(Task task);

// What the CRF gave (its marginals are not kept: pixels x labels floats).
struct CrfOutcome {
  cv::Mat disparity;           // stereo: CV_32FC1, winner-take-all on -log Q, sub-pixel
  cv::Mat confidence;          // stereo: CV_32FC1 in [0, 1], 1 - entropy(Q) / log(disparities)
  cv::Mat left_right_checked;  // stereo with left_right_check: disparity where the right view's CRF agrees, NaN elsewhere
  cv::Mat flow;                // flow: CV_32FC2, the candidate of largest marginal, refined
  cv::Mat change;              // change: CV_32FC1, the marginal of "changed"
  int iterations = 0;
  std::vector<double> iteration_ms;
  bool on_device = false;      // ran on the Vulkan device (else the CPU reference)
};

struct MatchResult {
  MatchSpec spec;
  int width = 0, height = 0;
  // (y * width + x) * candidates + c: cost = -H / kStumpOne, lower is a better match;
  // NaN where the candidate leaves the second image.
  std::vector<float> cost;
  cv::Mat valid;          // stereo, flow: CV_8UC1, 255 where inverse matching agrees
  cv::Mat disparity;      // stereo: CV_32FC1 winner-take-all with sub-pixel refinement
  cv::Mat flow;           // flow: CV_32FC2 winner-take-all, refined on the candidate grid
  cv::Mat change;         // change: CV_32FC1 probability of change, 1 / (1 + exp(2H))
  cv::Mat change_overlay; // change: CV_8UC3, the change (P > 0.5; after the CRF with it) in red over the second image
  std::optional<CrfOutcome> crf;
  cv::Mat sgm_disparity;  // stereo with SGM: CV_32FC1, NaN where SGM's left-right check fails
  cv::Mat refined_flow;   // flow with refinement: CV_32FC2 at the size of the frames as read
  cv::Mat dis_flow;       // flow with DIS fusion: DIS's flow of those frames
  cv::Mat fused_flow;     // flow with DIS fusion: refined_flow and dis_flow fused, refined
  cv::Mat fusion_choice;  // flow with DIS fusion: CV_8UC1, 0 where the learned vector was taken, 1 DIS's
  MatchTimings timings;   // features and volume (zero when the volume was given)
  double crf_ms = 0.0;    // the CRF, both views with the left-right check
  double sgm_ms = 0.0;     // stereo: the fused SGM; flow: SGM over the candidate grid
  double refine_ms = 0.0;
  double fusion_ms = 0.0;  // flow: the census cost and its fusion with the learned one
  double dis_ms = 0.0;     // flow with DIS fusion: DIS's flow, then the fusion and its refinement
  double proposal_fusion_ms = 0.0;
  bool sgm_on_device = false;  // the aggregation ran on the matcher's Vulkan device
  bool flow_decided_after_sgm = false;  // flow: the winner-take-all read the SGM-aggregated cost
  float sgm_learned_share = 0.0f;  // the learned cost's share in SGM's cost (1: no census)

  // One line: the share passing inverse matching and the CRF's iterations and times.
  std::string summary() const;
};

// std::invalid_argument for a left-right check without a CRF or outside
// stereo, SGM outside stereo, the refinement or census fusion outside flow, or DIS fusion
// without the refinement.
void check_regularisation(Task task, const Regularisation& regularisation);

// The pair as read, before it was resized for matching; empty: the matched frames are
// the frames as read. Flow's refinement ends at their size.
struct FramesAsRead {
  cv::Mat first, second;
};

// A pair as it is matched: resized by `scale` (datasets::resize_image), with the frames
// as read where that changed their size.
struct MatchFrames {
  cv::Mat first, second;
  FramesAsRead as_read;
};
MatchFrames frames_for_matching(const cv::Mat& first, const cv::Mat& second, double scale);

// Everything derived from `cost`, Matcher::cost_volume's of `first` and `second` for
// `spec` (the CRF's colour features: `first`, and `second` for the right view). The CRF
// runs on `device`, or on the CPU reference when it is null. std::invalid_argument where
// check_regularisation refuses or `as_read` is not the matched pair's size or larger.
MatchResult derive_match_result(const MatchSpec& spec, std::vector<float> cost, const cv::Mat& first,
                                const cv::Mat& second, const Regularisation& regularisation,
                                const vk::Context* device, const FramesAsRead& as_read = {});

// The volume on the matcher's path, then derive_match_result (the CRF where the volume
// was computed).
MatchResult match_pair(const Matcher& matcher, const cv::Mat& first, const cv::Mat& second, const MatchSpec& spec,
                       const Regularisation& regularisation, const BandProgress& progress = {},
                       const FramesAsRead& as_read = {});

}  // namespace matchboost
