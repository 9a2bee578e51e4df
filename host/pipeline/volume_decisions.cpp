#include "host/pipeline/volume_decisions.hpp"

#include "host/pipeline/matcher.hpp"
#include "host/pipeline/sub_pixel.hpp"
#include "util/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost {

namespace {

void require_volume(std::span<const float> cost, int width, int height, std::size_t candidates, const char* what) {
  if (cost.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * candidates)
    throw std::invalid_argument(std::string(what) + ": the volume does not hold width x height x candidates costs");
}

// The candidate of least finite cost among a pixel's n (ties: the earlier one); n if none.
std::size_t least_cost_candidate(const float* pixel, std::size_t n) {
  std::size_t best = n;
  for (std::size_t c = 0; c < n; ++c)
    if (std::isfinite(pixel[c]) && (best == n || pixel[c] < pixel[best])) best = c;
  return best;
}

}  // namespace

cv::Mat flow_winner_take_all(std::span<const float> cost, int width, int height,
                             std::span<const CandidateOffset> candidates) {
  const std::size_t n = candidates.size();
  require_volume(cost, width, height, n, "flow winner-take-all");
  cv::Mat flow(height, width, CV_32FC2, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  const auto side = static_cast<std::size_t>(flow_grid_side(candidates));  // 0: no grid, no refinement
  const float step_x = side > 1 ? static_cast<float>(candidates[1].dx - candidates[0].dx) : 0.0f;
  const float step_y = side > 1 ? static_cast<float>(candidates[side].dy - candidates[0].dy) : 0.0f;
  const float* pixel = cost.data();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x, pixel += n) {
      const std::size_t best = least_cost_candidate(pixel, n);
      if (best == n) continue;
      cv::Vec2f v{static_cast<float>(candidates[best].dx), static_cast<float>(candidates[best].dy)};
      if (side > 2) {  // a parabola along each grid axis through the winner's neighbours
        const std::size_t column = best % side, row = best / side;
        if (column > 0 && column + 1 < side)
          v[0] += step_x * parabola_vertex_offset(pixel[best - 1], pixel[best], pixel[best + 1]);
        if (row > 0 && row + 1 < side)
          v[1] += step_y * parabola_vertex_offset(pixel[best - side], pixel[best], pixel[best + side]);
      }
      flow.at<cv::Vec2f>(y, x) = v;
    }
  return flow;
}

cv::Mat flow_inverse_match_valid(std::span<const float> cost, int width, int height,
                                 std::span<const CandidateOffset> candidates, int tolerance) {
  const std::size_t n = candidates.size();
  require_volume(cost, width, height, n, "flow inverse matching");
  const auto side = static_cast<std::size_t>(flow_grid_side(candidates));
  if (side == 0) throw std::invalid_argument("flow inverse matching: the candidates are not a flow_candidates grid");
  const auto pixel = [width](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  };
  // The second frame's winners, one row of x2 per task: candidates in order, strict <, so
  // ties keep the earlier candidate as in least_cost_candidate.
  std::vector<std::int32_t> second_best(pixel(0, height), -1);
  parallel_for(0, height, [&](std::ptrdiff_t row) {
    const int y2 = static_cast<int>(row);
    std::vector<float> best_cost(static_cast<std::size_t>(width), 0.0f);
    std::int32_t* best = second_best.data() + pixel(0, y2);
    for (std::size_t k = 0; k < n; ++k) {
      const int y1 = y2 - candidates[k].dy;
      if (y1 < 0 || y1 >= height) continue;
      for (int x2 = std::max(0, candidates[k].dx), x1 = x2 - candidates[k].dx; x2 < width && x1 < width; ++x2, ++x1) {
        const float c = cost[pixel(x1, y1) * n + k];
        const auto x = static_cast<std::size_t>(x2);
        if (std::isfinite(c) && (best[x] < 0 || c < best_cost[x])) {
          best[x] = static_cast<std::int32_t>(k);
          best_cost[x] = c;
        }
      }
    }
  });
  cv::Mat valid(height, width, CV_8UC1, cv::Scalar(0));
  parallel_for(0, height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < width; ++x) {
      const std::size_t k = least_cost_candidate(cost.data() + pixel(x, y) * n, n);
      if (k == n) continue;
      const int x2 = x + candidates[k].dx, y2 = y + candidates[k].dy;
      if (x2 < 0 || x2 >= width || y2 < 0 || y2 >= height) continue;
      const std::int32_t back = second_best[pixel(x2, y2)];
      if (back < 0) continue;
      const auto b = static_cast<std::size_t>(back);
      const auto column_gap = std::abs(static_cast<long>(b % side) - static_cast<long>(k % side));
      const auto row_gap = std::abs(static_cast<long>(b / side) - static_cast<long>(k / side));
      if (column_gap <= tolerance && row_gap <= tolerance) valid.at<std::uint8_t>(y, x) = 255;
    }
  });
  return valid;
}

cv::Mat change_probability(std::span<const float> cost, int width, int height) {
  if (cost.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw std::invalid_argument("change probability: the volume does not hold one cost per pixel");
  cv::Mat p(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double h = -static_cast<double>(cost[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]);
      p.at<float>(y, x) = static_cast<float>(1.0 / (1.0 + std::exp(2.0 * h)));
    }
  return p;
}

}  // namespace matchboost
