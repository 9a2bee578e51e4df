#pragma once
// Candidates on a grid of cells. A representation sampled on cells of `cell` x `cell`
// pixels (the bags of words) reads its integral images at the pixels' cells only
// (kernels_ref/stumps.cpp: p = x / cell), so a stump's value at (x1, x2) depends on x1
// and x2 through their cells alone: every pixel of a cell, and every candidate landing
// in the same cell of image 2, gets the same sum. The fast CPU path therefore evaluates
// the stumps once per cell and *cell offset* (p2 - p1), which is a problem of the same
// form on the grid at cell 1, and then copies each sum to the pixel candidates that
// share it. For stereo with D disparities and 4 x 4 cells that is about D / 4 + 2 tests
// per cell instead of 16 D. The sums are int32 and wrap, so the volume is the
// reference's bit for bit.

#include "kernels_ref/stumps.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

struct CellCandidates {
  int cell = 1;
  std::size_t pixel_candidates = 0;  // the candidate list these offsets serve
  // The distinct cell offsets, by dy ascending, then dx descending: stereo candidates
  // give a stereo list again ((-k, 0) for consecutive k), which the stereo path takes.
  std::vector<CandidateOffset> offsets;
  // index[(ry * cell + rx) * pixel_candidates + c]: the offset of candidate c for a pixel
  // at place (rx, ry) in its cell.
  std::vector<std::uint32_t> index;
};

// The cell offsets of `candidates` on cells of `cell` pixels (>= 1).
CellCandidates cell_candidates(std::span<const CandidateOffset> candidates, int cell);

// Adds the per-cell sums to the pixel accumulator: for every pixel (x, y) of rows
// [row_begin, row_end) and candidate c inside the width x height image,
// acc[((y - row_begin) * width + x) * candidates + c] += cell_sums[((y / cell -
// cell_row_begin) * grid_width + x / cell) * offsets + index of c], both laid out as
// accumulate_stumps_ref lays out its accumulator (cell_sums on the grid).
void add_cell_sums(const CellCandidates& cells, std::span<const CandidateOffset> candidates, int width, int height,
                   int grid_width, int row_begin, int row_end, int cell_row_begin,
                   std::span<const std::int32_t> cell_sums, std::span<std::int32_t> acc);

}  // namespace matchboost
