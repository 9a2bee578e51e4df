#include "host/stumps/stumps_fast_stereo.hpp"
#include "kernels_ref/cell_candidates.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace matchboost {
namespace {

std::vector<CandidateOffset> disparities(int d_min, int d_max) {
  std::vector<CandidateOffset> out;
  for (int d = d_min; d <= d_max; ++d) out.push_back({-d, 0});
  return out;
}

// Stereo disparities 0..63 on 4 x 4 cells: x2 = x - d lands 0..16 cells to the left
// (place 0 of a cell reaches 16 cells at d = 61..63), a stereo list again.
TEST(CellCandidates, StereoDisparitiesGiveConsecutiveCellShifts) {
  const std::vector<CandidateOffset> candidates = disparities(0, 63);
  const CellCandidates cells = cell_candidates(candidates, 4);
  ASSERT_EQ(cells.offsets.size(), 17u);
  for (std::size_t k = 0; k < cells.offsets.size(); ++k) {
    EXPECT_EQ(cells.offsets[k].dx, -static_cast<int>(k));
    EXPECT_EQ(cells.offsets[k].dy, 0);
  }
  int d_min = -1;
  EXPECT_TRUE(is_stereo_range(cells.offsets, d_min));
  EXPECT_EQ(d_min, 0);
  // A pixel at place 1 of its cell, d = 2: x2 is at place 3 of the cell to the left.
  EXPECT_EQ(cells.offsets[cells.index[(0 * 4 + 1) * 64 + 2]].dx, -1);
  // Place 3, d = 3: the same cell; place 0, d = 1: one cell left.
  EXPECT_EQ(cells.offsets[cells.index[3 * 64 + 3]].dx, 0);
  EXPECT_EQ(cells.offsets[cells.index[0 * 64 + 1]].dx, -1);
}

// Negative disparities reach right, and flow offsets map both axes with floor division.
TEST(CellCandidates, NegativeOffsetsRoundTowardsMinusInfinity) {
  const CellCandidates stereo = cell_candidates(disparities(-5, -1), 3);
  EXPECT_EQ(stereo.offsets.front().dx, 2);  // place 2, d = -5: 2 + 5 = 7 -> 2 cells right
  EXPECT_EQ(stereo.offsets.back().dx, 0);   // place 0, d = -1: 1 -> same cell
  const std::vector<CandidateOffset> flow = {{-1, -1}, {2, 0}, {0, 3}};
  const CellCandidates cells = cell_candidates(flow, 2);
  // Place (0, 0): (-1, -1) -> (-1, -1) cells; (2, 0) -> (1, 0); (0, 3) -> (0, 1).
  // Place (1, 1): (-1, -1) -> (0, 0); (2, 0) -> (1, 0); (0, 3) -> (0, 2).
  const auto at = [&](int rx, int ry, int c) { return cells.offsets[cells.index[static_cast<std::size_t>((ry * 2 + rx) * 3 + c)]]; };
  EXPECT_EQ(at(0, 0, 0).dx, -1);
  EXPECT_EQ(at(0, 0, 0).dy, -1);
  EXPECT_EQ(at(0, 0, 2).dy, 1);
  EXPECT_EQ(at(1, 1, 0).dx, 0);
  EXPECT_EQ(at(1, 1, 0).dy, 0);
  EXPECT_EQ(at(1, 1, 1).dx, 1);
  EXPECT_EQ(at(1, 1, 2).dy, 2);
  for (std::size_t i = 1; i < cells.offsets.size(); ++i) {  // distinct, by dy, then dx descending
    const CandidateOffset a = cells.offsets[i - 1], b = cells.offsets[i];
    EXPECT_TRUE(a.dy < b.dy || (a.dy == b.dy && a.dx > b.dx));
  }
}

// The spread adds the cell sum of each pixel's cell and cell offset, and nothing to
// candidates outside the image.
TEST(CellCandidates, CellSumsReachEveryPixelOfTheCellAndNothingOutside) {
  const std::vector<CandidateOffset> candidates = disparities(0, 2);
  const CellCandidates cells = cell_candidates(candidates, 2);  // offsets 0, -1
  const int width = 5, height = 3, grid_width = 3;
  // Cell rows 0..1, 3 cells each, 2 offsets: value = 100 * row + 10 * column + offset.
  std::vector<std::int32_t> sums;
  for (int py = 0; py < 2; ++py)
    for (int px = 0; px < grid_width; ++px)
      for (int k = 0; k < 2; ++k) sums.push_back(100 * py + 10 * px + k);
  std::vector<std::int32_t> acc(static_cast<std::size_t>(2 * width * 3), 1);
  add_cell_sums(cells, candidates, width, height, grid_width, 1, 3, 0, sums, acc);
  const auto value = [&](int y, int x, int c) { return acc[static_cast<std::size_t>(((y - 1) * width + x) * 3 + c)]; };
  EXPECT_EQ(value(1, 0, 0), 1 + 0 + 0);     // row 1 is in cell row 0; x 0, d 0: same cell
  EXPECT_EQ(value(1, 0, 1), 1);             // x2 = -1: outside, unchanged
  EXPECT_EQ(value(1, 3, 2), 1 + 10 + 1);    // x 3 (cell 1, place 1), d 2: x2 1 in cell 0
  EXPECT_EQ(value(1, 3, 1), 1 + 10 + 0);    // x2 2: cell 1
  EXPECT_EQ(value(2, 4, 1), 1 + 100 + 20 + 1);  // row 2: cell row 1; x 4 (cell 2, place 0), x2 3 in cell 1
  EXPECT_THROW(add_cell_sums(cells, candidates, width, height, grid_width, 1, 3, 1, sums, acc), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
