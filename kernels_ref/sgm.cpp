#include "kernels_ref/sgm.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace matchboost {

namespace {

// Adds L_r of one direction to `sum`. Pixels are visited row by row in the direction's
// order (dy >= 0: top to bottom; dx >= 0: left to right), so p - r is always done before
// p; L_r is kept for the previous and the current row only. The labels are `grid`'s, and
// P1 is paid to a label's grid neighbours (one step in either axis or both); a stereo
// volume is the grid of one row, where those are d - 1 and d + 1.
void aggregate_path(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                    SgmLabelGrid grid, const SgmParams& params, SgmDirection r, std::span<std::uint16_t> sum) {
  const auto D = static_cast<std::size_t>(grid.columns) * static_cast<std::size_t>(grid.rows);
  const auto row_size = static_cast<std::size_t>(width) * D;
  std::vector<int> previous(row_size), current(row_size);
  // The least L of a label's grid neighbours (not the label itself).
  const auto least_neighbour = [&](const int* lp, int k) {
    const int column = k % grid.columns, row = k / grid.columns;
    int least = std::numeric_limits<int>::max();
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int c = column + dx, rr = row + dy;
        if ((dx == 0 && dy == 0) || c < 0 || c >= grid.columns || rr < 0 || rr >= grid.rows) continue;
        least = std::min(least, lp[rr * grid.columns + c]);
      }
    return least;
  };
  for (int step_y = 0; step_y < height; ++step_y) {
    const int y = r.dy >= 0 ? step_y : height - 1 - step_y;
    for (int step_x = 0; step_x < width; ++step_x) {
      const int x = r.dx >= 0 ? step_x : width - 1 - step_x;
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      const std::uint8_t* c = cost.data() + p * D;
      int* l = current.data() + static_cast<std::size_t>(x) * D;
      const int px = x - r.dx, py = y - r.dy;
      if (px < 0 || px >= width || py < 0 || py >= height) {
        for (std::size_t k = 0; k < D; ++k) l[k] = c[k];
      } else {
        // p - r lies in this row (horizontal paths) or in the previous one.
        const int* lp = (r.dy == 0 ? current.data() : previous.data()) + static_cast<std::size_t>(px) * D;
        const int step = std::abs(static_cast<int>(grey[p]) -
                                  static_cast<int>(grey[static_cast<std::size_t>(py) * static_cast<std::size_t>(width) +
                                                        static_cast<std::size_t>(px)]));
        const int p2 = std::max(params.p1, params.p2 / std::max(1, step));
        const int lowest = *std::min_element(lp, lp + D);
        for (std::size_t k = 0; k < D; ++k) {
          int best = std::min(lp[k], lowest + p2);
          const int neighbour = least_neighbour(lp, static_cast<int>(k));
          if (neighbour != std::numeric_limits<int>::max()) best = std::min(best, neighbour + params.p1);
          l[k] = c[k] + best - lowest;
        }
      }
      std::uint16_t* s = sum.data() + p * D;
      for (std::size_t k = 0; k < D; ++k) s[k] = static_cast<std::uint16_t>(s[k] + l[k]);
    }
    std::swap(previous, current);
  }
}

}  // namespace

void check_sgm_input(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                     int disparities, const SgmParams& params) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width < 1 || height < 1 || disparities < 1 || cost.size() != pixels * static_cast<std::size_t>(disparities) ||
      grey.size() != pixels)
    throw std::invalid_argument("SGM: the volume or the image does not match width x height x disparities");
  if (params.p1 < 0 || params.p2 < params.p1 || params.p2 > 7936)
    throw std::invalid_argument("SGM: the penalties need 0 <= P1 <= P2 <= 7936");
}

SgmSums sgm_aggregate(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                      int disparities, const SgmParams& params) {
  check_sgm_input(cost, grey, width, height, disparities, params);
  SgmSums sum(cost.size(), 0);
  for (const SgmDirection r : kSgmDirections) aggregate_path(cost, grey, width, height, {disparities, 1}, params, r, sum);
  return sum;
}

SgmSums sgm_aggregate_grid(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                           int height, SgmLabelGrid grid, const SgmParams& params) {
  if (grid.columns < 1 || grid.rows < 1) throw std::invalid_argument("SGM: the label grid needs at least one label");
  check_sgm_input(cost, grey, width, height, grid.columns * grid.rows, params);
  SgmSums sum(cost.size(), 0);
  for (const SgmDirection r : kSgmDirections) aggregate_path(cost, grey, width, height, grid, params, r, sum);
  return sum;
}

}  // namespace matchboost
