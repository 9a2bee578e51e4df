#pragma once
// Semi-global matching as a stereo method: an 8-bit cost volume aggregated along 8 paths
// (kernels_ref/sgm.hpp), the winner-take-all disparity on the aggregated volume with
// sub-pixel refinement, a 3 x 3 median, and the left-right check read from the same
// aggregated volume (the right view's winner at x - d within 1 px, inverse_match_valid).
// With the census cost (kernels_ref/census.hpp) this is libSGM's recipe and the yardstick
// a learned matching cost has to pass.
#include "host/pipeline/disparity.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/census.hpp"
#include "kernels_ref/sgm.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// S of sgm_aggregate for `cost` over the CV_8UC3 left image, on `device` when one is
// given (host/sgm/sgm_device.hpp), else on the fast CPU path: the same bits either way.
SgmSums sgm_aggregated(std::span<const std::uint8_t> cost, const cv::Mat& left_bgr, int disparities,
                       const SgmParams& params, const vk::Context* device = nullptr);

// The disparities of an aggregated volume: winner-take-all with sub-pixel refinement, a
// 3 x 3 median, NaN where the left-right check fails. CV_32FC1.
cv::Mat sgm_disparity(const AggregatedVolume& volume);

// `cost` as sgm_aggregate takes it, for disparities d_min .. d_min + disparities - 1 of
// the CV_8UC3 left image: sgm_aggregated, then the disparities of that volume.
cv::Mat sgm_disparity(std::span<const std::uint8_t> cost, const cv::Mat& left_bgr, int d_min, int disparities,
                      const SgmParams& params, const vk::Context* device = nullptr);

// Census of both grey images, its Hamming cost over 0 .. max_disparity, then
// sgm_disparity. left, right: CV_8UC3 of one size. With `device`, census and SGM run there
// (host/sgm/census_device.hpp): the same bits.
cv::Mat census_sgm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity,
                             const CensusWindow& window = {}, const SgmParams& params = {},
                             const vk::Context* device = nullptr);

// The Hamming cost of the census of both grey images over d_min .. d_min + disparities - 1
// (census_cost_volume's bytes; on `device` when one is given: the same bits).
std::vector<std::uint8_t> census_cost_bytes(const cv::Mat& left, const cv::Mat& right, int d_min, int disparities,
                                            const CensusWindow& window = {}, const vk::Context* device = nullptr);

// The Hamming cost of census_sgm_disparity over d_min .. d_min + disparities - 1 as
// floats, NaN where x - d leaves the right image (as the learned volume marks it), for
// normalise_cost and fusion.
std::vector<float> census_cost(const cv::Mat& left, const cv::Mat& right, int d_min, int disparities,
                               const CensusWindow& window = {}, const vk::Context* device = nullptr);

// Costs of different scales made comparable (a learned volume, a census volume):
// rho = 1 - exp(-max(0, c - c0) / s), c0 the volume's 1st percentile of finite costs,
// s its median minus c0 (1 where that is 0); rho in [0, 1), NaN stays NaN. Percentiles
// are order statistics (element floor(q (n - 1)) of the sorted finite costs).
std::vector<float> normalise_cost(std::span<const float> cost);

// normalise_cost's c0 and s of a volume ({0, 1} when it has no finite cost).
struct CostScale {
  float floor = 0.0f;   // c0: the 1st percentile
  float spread = 1.0f;  // s: the median minus c0, 1 where that is 0
};
CostScale cost_scale(std::span<const float> cost);
// normalise_cost with that scale already taken (its percentiles sort a copy of the volume).
std::vector<float> normalise_cost(std::span<const float> cost, const CostScale& scale);

// lambda * a + (1 - lambda) * b per element, both normalised; NaN where either is.
std::vector<float> fuse_costs(std::span<const float> a, std::span<const float> b, float lambda);

// A normalised volume as SGM's 8-bit costs: round(254 rho), 255 (the largest) where NaN.
std::vector<std::uint8_t> sgm_cost_bytes(std::span<const float> normalised);

// The learned cost fused with census through SGM: matchboost's SGM regularisation.
// Penalties on the normalised 0..254 scale. P1 40, P2 480 were the best of (20, 240),
// (40, 240), (40, 480), (80, 960) on the Middlebury 2005/2006 training scenes, for the
// first shipped model and again for the one with fine channels; the learned cost's share
// 0.75 was the best of 0.25, 0.5, 0.75 and 1 there for the model with fine channels
// (bad-2 12.28, 10.69, 10.07, 10.38 %; docs/models.md).
struct FusedSgmParams {
  SgmParams penalties{40, 480};
  float learned_share = 0.75f;  // 1: the learned cost alone; 0: census alone
  CensusWindow census;
};

// `learned`: the classifier's volume of left and right (cost = -H, NaN outside) over
// d_min .. d_min + disparities - 1, fused with census: the 8-bit cost SGM aggregates.
std::vector<std::uint8_t> fused_sgm_cost(std::span<const float> learned, const cv::Mat& left, const cv::Mat& right,
                                         int d_min, int disparities, const FusedSgmParams& params,
                                         const vk::Context* device = nullptr);

// The same through SGM: CV_32FC1 disparities, NaN where the left-right check fails;
// census and the aggregation on `device` when one is given.
cv::Mat fused_sgm_disparity(std::span<const float> learned, const cv::Mat& left, const cv::Mat& right, int d_min,
                            int disparities, const FusedSgmParams& params, const vk::Context* device = nullptr);

}  // namespace matchboost
