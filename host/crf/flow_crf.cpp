#include "host/crf/flow_crf.hpp"

#include "host/crf/device_mean_field.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/volume_decisions.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost {

CrfParams flow_crf_defaults() {
  CrfParams params;
  params.weight = 64.0f;
  return params;
}

FlowCrfResult regularise_flow(std::span<const float> cost, const cv::Mat& first_bgr,
                              std::span<const CandidateOffset> candidates, const cv::Mat& valid,
                              const CrfParams& params, const vk::Context* device) {
  if (params.planarity) throw std::invalid_argument("flow CRF: local planes are for disparities (planarity off)");
  const int labels = static_cast<int>(candidates.size());
  if (cost.size() != first_bgr.total() * candidates.size())
    throw std::invalid_argument("flow CRF: the volume is not " + std::to_string(first_bgr.cols) + " x " +
                                std::to_string(first_bgr.rows) + " x " + std::to_string(labels));
  CrfParams grid = params;
  grid.label_columns = flow_grid_side(candidates);
  if (grid.label_columns == 0)
    throw std::invalid_argument("flow CRF: the candidates are not a square grid of evenly spaced vectors, x fastest");
  const std::vector<float> colour = crf_colour(first_bgr);
  if (valid.type() != CV_8UC1 || valid.size() != first_bgr.size())
    throw std::invalid_argument("flow CRF: the validity mask is not CV_8UC1 of the frame's size");
  const std::vector<float> unary = unary_from_cost(cost, candidates.size(), valid);
  const CrfImage image{first_bgr.cols, first_bgr.rows, colour};
  FlowCrfResult result;
  result.mean_field = device ? DeviceMeanField(*device, image, labels, grid).run(unary)
                             : mean_field(image, unary, labels, grid);
  result.flow = flow_winner_take_all(marginals_as_cost(result.mean_field.q), first_bgr.cols, first_bgr.rows, candidates);
  return result;
}

}  // namespace matchboost
