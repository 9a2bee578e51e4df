#include "host/flow/flow_census.hpp"

#include "host/sgm/sgm_stereo.hpp"

#include <opencv2/imgproc.hpp>

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost {

namespace {

std::vector<std::uint64_t> census_of(const cv::Mat& bgr, const CensusWindow& window) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return census_transform(std::span<const std::uint8_t>(grey.ptr<std::uint8_t>(), grey.total()), grey.cols, grey.rows,
                          window);
}

}  // namespace

std::vector<float> flow_census_cost(const cv::Mat& first, const cv::Mat& second,
                                    std::span<const CandidateOffset> candidates, const CensusWindow& window) {
  if (first.type() != CV_8UC3 || second.type() != CV_8UC3 || first.size() != second.size())
    throw std::invalid_argument("flow census cost: the frames must be CV_8UC3 of one size");
  const std::vector<std::uint64_t> a = census_of(first, window), b = census_of(second, window);
  const int width = first.cols, height = first.rows;
  const std::size_t n = candidates.size();
  std::vector<float> cost(a.size() * n, std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      for (std::size_t c = 0; c < n; ++c) {
        const int x2 = x + candidates[c].dx, y2 = y + candidates[c].dy;
        if (x2 < 0 || x2 >= width || y2 < 0 || y2 >= height) continue;
        cost[p * n + c] = static_cast<float>(
            std::popcount(a[p] ^ b[static_cast<std::size_t>(y2) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x2)]));
      }
    }
  return cost;
}

std::vector<float> fuse_flow_census(std::span<const float> learned, const cv::Mat& first, const cv::Mat& second,
                                    std::span<const CandidateOffset> candidates, const FlowCensusFusion& params) {
  if (learned.size() != first.total() * candidates.size())
    throw std::invalid_argument("flow census fusion: the learned volume is not pixels x candidates");
  if (!(params.learned_share >= 0.0f && params.learned_share <= 1.0f))
    throw std::invalid_argument("flow census fusion: the learned share must lie in [0, 1]");
  const CostScale learned_scale = cost_scale(learned);  // once: it normalises and gives the units back
  std::vector<float> fused = fuse_costs(normalise_cost(learned, learned_scale),
                                        normalise_cost(flow_census_cost(first, second, candidates, params.census)),
                                        params.learned_share);
  for (float& c : fused) c *= learned_scale.spread;
  return fused;
}

}  // namespace matchboost
