// The census transform, its Hamming cost and semi-global matching (kernels_ref/census.hpp,
// kernels_ref/sgm.hpp, host/sgm/sgm_stereo.hpp): hand-worked values, the recurrence
// against a direct recursive evaluation of its definition, and a shifted scene.

#include "host/sgm/sgm_fast.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "kernels_ref/census.hpp"
#include "kernels_ref/sgm.hpp"
#include "stack_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <stdexcept>
#include <tuple>

namespace matchboost {
namespace {

TEST(Census, BitsInWindowOrderWithTheBorderReplicated) {
  // 3 x 2 image; 3 x 3 windows, 8 bits: window pixels in row-major order, centre skipped.
  const std::vector<std::uint8_t> grey = {5, 1, 9,  //
                                          2, 5, 7};
  const std::vector<std::uint64_t> c = census_transform(grey, 3, 2, {3, 3});
  // Centre (1, 0) = 1: the window rows are y = -1 (replicated row 0), 0, 1. Nothing is
  // darker than 1.
  EXPECT_EQ(c[1], 0u);
  // Centre (1, 1) = 5: window rows y = 0 (5 1 9), y = 1 (2 _ 7), y = 2 (replicated: 2 5 7).
  // Darker: 1 (bit 1), 2 (bit 3), 2 (bit 5).
  EXPECT_EQ(c[4], (1u << 1) | (1u << 3) | (1u << 5));
  // Centre (0, 0) = 5, x = -1 replicates column 0: rows (5 5 1), (5 _ 1), (2 2 5).
  EXPECT_EQ(c[0], (1u << 2) | (1u << 4) | (1u << 5) | (1u << 6));
  EXPECT_THROW(census_transform(grey, 3, 2, {4, 3}), std::invalid_argument);
  EXPECT_THROW(census_transform(grey, 3, 2, {11, 7}), std::invalid_argument);  // 76 bits
}

TEST(Census, HammingCostAndTheOutsideCost) {
  const std::vector<std::uint64_t> left = {0b1011, 0b0001, 0b1111}, right = {0b0000, 0b0011, 0b1110};
  const std::vector<std::uint8_t> cost = census_cost_volume(left, right, 3, 1, -1, 3);  // d = -1, 0, 1
  const std::vector<std::uint8_t> expected = {
      1, 3, kCensusOutside,  // x = 0 (1011): right x = 1 (0011), 0 (0000), -1
      4, 1, 1,               // x = 1 (0001): right x = 2 (1110), 1, 0
      kCensusOutside, 1, 2,  // x = 2 (1111): right x = 3, 2 (1110), 1 (0011)
  };
  EXPECT_EQ(cost, expected);
}

// L_r(p, d) straight from its definition, recursively along the path (memoised), for a
// check of the row-by-row implementation; labels on `grid` (stereo: one row), P1 to the
// labels one grid step away in x, y or both.
SgmSums aggregate_by_definition(const std::vector<std::uint8_t>& cost, const std::vector<std::uint8_t>& grey, int w,
                                int h, SgmLabelGrid grid, const SgmParams& params) {
  const int D = grid.columns * grid.rows;
  const int directions[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  SgmSums sum(cost.size(), 0);
  for (const auto& r : directions) {
    std::map<std::tuple<int, int, int>, int> memo;
    std::function<int(int, int, int)> L = [&](int x, int y, int d) -> int {
      if (const auto it = memo.find({x, y, d}); it != memo.end()) return it->second;
      const int c = cost[static_cast<std::size_t>((y * w + x) * D + d)];
      const int px = x - r[0], py = y - r[1];
      int value = c;
      if (px >= 0 && px < w && py >= 0 && py < h) {
        int lowest = L(px, py, 0);
        for (int k = 1; k < D; ++k) lowest = std::min(lowest, L(px, py, k));
        const int step = std::abs(grey[static_cast<std::size_t>(y * w + x)] - grey[static_cast<std::size_t>(py * w + px)]);
        const int p2 = std::max(params.p1, params.p2 / std::max(1, step));
        int best = std::min(L(px, py, d), lowest + p2);
        for (int k = 0; k < D; ++k) {
          const int dx = std::abs(k % grid.columns - d % grid.columns), dy = std::abs(k / grid.columns - d / grid.columns);
          if (k != d && dx <= 1 && dy <= 1) best = std::min(best, L(px, py, k) + params.p1);
        }
        value = c + best - lowest;
      }
      memo[{x, y, d}] = value;
      return value;
    };
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int d = 0; d < D; ++d) sum[static_cast<std::size_t>((y * w + x) * D + d)] += static_cast<std::uint16_t>(L(x, y, d));
  }
  return sum;
}

TEST(Sgm, EqualsItsDefinitionOnOddShapes) {
  testing::Random random(11);
  // Odd sizes, a single row, a single column, more disparities than columns.
  for (const auto& [w, h, D] : {std::tuple{7, 5, 4}, std::tuple{9, 1, 3}, std::tuple{1, 6, 5}, std::tuple{3, 4, 6}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(D));
    std::vector<std::uint8_t> cost(static_cast<std::size_t>(w * h * D)), grey(static_cast<std::size_t>(w * h));
    for (std::uint8_t& c : cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
    for (std::uint8_t& g : grey) g = static_cast<std::uint8_t>(random.uniform(0, 40));
    const SgmParams params{7, 90};
    EXPECT_EQ(sgm_aggregate(cost, grey, w, h, D, params), aggregate_by_definition(cost, grey, w, h, {D, 1}, params));
  }
}

// Over a grid of labels (flow's candidate vectors): square, oblong, a single column of
// labels, on odd image sizes; the reference and both builds of the fast path.
TEST(Sgm, OnALabelGridEqualsItsDefinition) {
  testing::Random random(17);
  for (const auto& [w, h, grid] : {std::tuple{5, 4, SgmLabelGrid{3, 3}}, std::tuple{3, 5, SgmLabelGrid{4, 2}},
                                   std::tuple{4, 3, SgmLabelGrid{1, 5}}, std::tuple{1, 1, SgmLabelGrid{2, 2}}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " grid " + std::to_string(grid.columns) + "x" +
                 std::to_string(grid.rows));
    const int D = grid.columns * grid.rows;
    std::vector<std::uint8_t> cost(static_cast<std::size_t>(w * h * D)), grey(static_cast<std::size_t>(w * h));
    for (std::uint8_t& c : cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
    for (std::uint8_t& g : grey) g = static_cast<std::uint8_t>(random.uniform(0, 40));
    const SgmParams params{9, 100};
    const SgmSums reference = sgm_aggregate_grid(cost, grey, w, h, grid, params);
    EXPECT_EQ(reference, aggregate_by_definition(cost, grey, w, h, grid, params));
    EXPECT_EQ(sgm_aggregate_grid_fast(cost, grey, w, h, grid, params, FastCpuKernel::best), reference);
    EXPECT_EQ(sgm_aggregate_grid_fast(cost, grey, w, h, grid, params, FastCpuKernel::baseline), reference);
  }
  // Flow-size grids and the largest penalties the 16-bit sums allow, fast path against reference.
  for (const auto& [w, h, grid, p1, p2] : {std::tuple{21, 13, SgmLabelGrid{9, 9}, 255, 7936},
                                           std::tuple{17, 6, SgmLabelGrid{25, 25}, 10, 120}}) {
    const int D = grid.columns * grid.rows;
    std::vector<std::uint8_t> cost(static_cast<std::size_t>(w * h * D)), grey(static_cast<std::size_t>(w * h));
    for (std::uint8_t& c : cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
    for (std::uint8_t& g : grey) g = static_cast<std::uint8_t>(random.uniform(0, 255));
    const SgmSums reference = sgm_aggregate_grid(cost, grey, w, h, grid, {p1, p2});
    EXPECT_EQ(sgm_aggregate_grid_fast(cost, grey, w, h, grid, {p1, p2}, FastCpuKernel::best), reference);
    EXPECT_EQ(sgm_aggregate_grid_fast(cost, grey, w, h, grid, {p1, p2}, FastCpuKernel::baseline), reference);
  }
  EXPECT_THROW(sgm_aggregate_grid(std::vector<std::uint8_t>(4), std::vector<std::uint8_t>(1), 1, 1, {0, 4}, {}),
               std::invalid_argument);
  EXPECT_THROW(sgm_aggregate_grid(std::vector<std::uint8_t>(5), std::vector<std::uint8_t>(1), 1, 1, {2, 2}, {}),
               std::invalid_argument);
}

// The fast CPU path (host/sgm/sgm_fast.hpp) against the reference, both of its builds,
// on odd shapes, more disparities than columns, flat and textured intensities, and the
// largest penalty the 16-bit sums allow.
TEST(Sgm, FastPathEqualsTheReferenceBitForBit) {
  testing::Random random(29);
  for (const auto& [w, h, D, p1, p2] : {std::tuple{37, 23, 17, 10, 120}, std::tuple{13, 1, 40, 40, 480},
                                        std::tuple{1, 19, 9, 0, 0}, std::tuple{64, 31, 64, 255, 7936}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(D));
    std::vector<std::uint8_t> cost(static_cast<std::size_t>(w * h * D)), grey(static_cast<std::size_t>(w * h));
    for (std::uint8_t& c : cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
    for (std::uint8_t& g : grey) g = static_cast<std::uint8_t>(random.uniform(0, 255));
    const SgmParams params{p1, p2};
    const SgmSums reference = sgm_aggregate(cost, grey, w, h, D, params);
    EXPECT_EQ(sgm_aggregate_fast(cost, grey, w, h, D, params, FastCpuKernel::best), reference);
    EXPECT_EQ(sgm_aggregate_fast(cost, grey, w, h, D, params, FastCpuKernel::baseline), reference);
  }
  EXPECT_THROW(sgm_aggregate_fast(std::vector<std::uint8_t>(12), std::vector<std::uint8_t>(4), 2, 2, 4, {}),
               std::invalid_argument);
}

TEST(Sgm, WithoutPenaltiesEveryPathIsTheCostItself) {
  testing::Random random(3);
  std::vector<std::uint8_t> cost(5 * 4 * 3), grey(5 * 4, 100);
  for (std::uint8_t& c : cost) c = static_cast<std::uint8_t>(random.uniform(0, 255));
  const SgmSums sum = sgm_aggregate(cost, grey, 5, 4, 3, {0, 0});
  for (std::size_t i = 0; i < cost.size(); ++i) EXPECT_EQ(sum[i], 8 * cost[i]) << i;
}

TEST(Sgm, RefusesWhatItCannotAggregate) {
  const std::vector<std::uint8_t> cost(12), grey(4);
  EXPECT_THROW(sgm_aggregate(cost, grey, 2, 2, 4, {}), std::invalid_argument);  // 16 costs expected
  EXPECT_THROW(sgm_aggregate(cost, grey, 2, 2, 3, {10, 5}), std::invalid_argument);
  EXPECT_THROW(sgm_aggregate(cost, grey, 2, 2, 3, {10, 8000}), std::invalid_argument);  // S could overflow uint16
}

// A textured scene shifted by 5 px: census + SGM finds the shift nearly everywhere the
// left pixel is seen in the right image, and the left-right check removes the columns
// that are not.
TEST(Sgm, CensusSgmFindsTheShiftOfATexturedScene) {
  constexpr int kWidth = 80, kHeight = 48, kShift = 5;
  const cv::Mat right = testing::textured_image(kWidth, kHeight, 21);
  cv::Mat left;
  cv::copyMakeBorder(right(cv::Rect(0, 0, kWidth - kShift, kHeight)), left, 0, 0, kShift, 0, cv::BORDER_REPLICATE);
  const cv::Mat disparity = census_sgm_disparity(left, right, 12);
  ASSERT_EQ(disparity.size(), left.size());
  int seen = 0, right_shift = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = kShift + 4; x < kWidth; ++x) {
      ++seen;
      right_shift += std::abs(disparity.at<float>(y, x) - kShift) <= 0.5f;
    }
  EXPECT_GT(right_shift, seen * 95 / 100);
  int checked_out = 0;
  for (int y = 0; y < kHeight; ++y) checked_out += std::isnan(disparity.at<float>(y, 0));
  EXPECT_GT(checked_out, kHeight / 2);  // column 0 matches nothing in the right view
}

}  // namespace
}  // namespace matchboost
