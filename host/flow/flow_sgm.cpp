#include "host/flow/flow_sgm.hpp"

#include "host/pipeline/matcher.hpp"
#include "host/sgm/sgm_fast.hpp"
#include "host/sgm/sgm_stereo.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost {

std::vector<float> flow_sgm_cost(std::span<const float> cost, const cv::Mat& first_bgr,
                                 std::span<const CandidateOffset> candidates, const FlowSgmParams& params) {
  const int side = flow_grid_side(candidates);
  if (side == 0) throw std::invalid_argument("flow SGM: the candidates form no square grid of vectors");
  if (first_bgr.type() != CV_8UC3 || cost.size() != first_bgr.total() * candidates.size())
    throw std::invalid_argument("flow SGM: the volume is not the CV_8UC3 frame's pixels x candidates");
  cv::Mat grey;
  cv::cvtColor(first_bgr, grey, cv::COLOR_BGR2GRAY);
  const std::vector<std::uint8_t> bytes = sgm_cost_bytes(normalise_cost(cost));
  const SgmSums sums = sgm_aggregate_grid_fast(bytes, {grey.ptr<std::uint8_t>(), grey.total()}, grey.cols, grey.rows,
                                               {side, side}, params.penalties);
  std::vector<float> aggregated(sums.size());
  for (std::size_t i = 0; i < sums.size(); ++i)
    aggregated[i] = std::isnan(cost[i]) ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(sums[i]);
  return aggregated;
}

}  // namespace matchboost
