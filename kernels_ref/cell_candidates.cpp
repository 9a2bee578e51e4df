#include "kernels_ref/cell_candidates.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <stdexcept>

namespace matchboost {

namespace {

int floor_div(int a, int b) { return a / b - (a % b != 0 && (a < 0) != (b < 0) ? 1 : 0); }

bool offset_order(CandidateOffset a, CandidateOffset b) { return a.dy != b.dy ? a.dy < b.dy : a.dx > b.dx; }

}  // namespace

CellCandidates cell_candidates(std::span<const CandidateOffset> candidates, int cell) {
  if (cell < 1) throw std::invalid_argument("cell candidates: cell size must be >= 1");
  CellCandidates out;
  out.cell = cell;
  out.pixel_candidates = candidates.size();
  // A pixel at place (rx, ry) of cell p and candidate (dx, dy) lands in cell
  // p + (floor((rx + dx) / cell), floor((ry + dy) / cell)) (x2 = x + dx >= 0 inside the image).
  const auto offset_of = [&](int rx, int ry, CandidateOffset o) {
    return CandidateOffset{floor_div(rx + o.dx, cell), floor_div(ry + o.dy, cell)};
  };
  for (int ry = 0; ry < cell; ++ry)
    for (int rx = 0; rx < cell; ++rx)
      for (const CandidateOffset o : candidates) out.offsets.push_back(offset_of(rx, ry, o));
  std::sort(out.offsets.begin(), out.offsets.end(), offset_order);
  out.offsets.erase(std::unique(out.offsets.begin(), out.offsets.end(),
                                [](CandidateOffset a, CandidateOffset b) { return a.dx == b.dx && a.dy == b.dy; }),
                    out.offsets.end());
  out.index.reserve(static_cast<std::size_t>(cell) * static_cast<std::size_t>(cell) * candidates.size());
  for (int ry = 0; ry < cell; ++ry)
    for (int rx = 0; rx < cell; ++rx)
      for (const CandidateOffset o : candidates) {
        const auto at = std::lower_bound(out.offsets.begin(), out.offsets.end(), offset_of(rx, ry, o), offset_order);
        out.index.push_back(static_cast<std::uint32_t>(at - out.offsets.begin()));
      }
  return out;
}

void add_cell_sums(const CellCandidates& cells, std::span<const CandidateOffset> candidates, int width, int height,
                   int grid_width, int row_begin, int row_end, int cell_row_begin,
                   std::span<const std::int32_t> cell_sums, std::span<std::int32_t> acc) {
  const int cell = cells.cell;
  const std::size_t n = candidates.size(), offsets = cells.offsets.size();
  if (n != cells.pixel_candidates) throw std::invalid_argument("cell candidates: made for another candidate list");
  const int cell_row_end = (row_end - 1) / cell + 1;
  if (row_begin >= row_end) return;
  if (row_begin / cell < cell_row_begin ||
      cell_sums.size() != static_cast<std::size_t>(cell_row_end - cell_row_begin) * static_cast<std::size_t>(grid_width) * offsets ||
      acc.size() != static_cast<std::size_t>(row_end - row_begin) * static_cast<std::size_t>(width) * n)
    throw std::invalid_argument("cell candidates: the cell sums or the accumulator do not cover the rows");
  parallel_for(row_begin, row_end, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    std::int32_t* out = acc.data() + static_cast<std::size_t>(y - row_begin) * static_cast<std::size_t>(width) * n;
    const std::int32_t* sums_row =
        cell_sums.data() + static_cast<std::size_t>(y / cell - cell_row_begin) * static_cast<std::size_t>(grid_width) * offsets;
    for (int x = 0; x < width; ++x) {
      const std::int32_t* sums = sums_row + static_cast<std::size_t>(x / cell) * offsets;
      const std::uint32_t* index = cells.index.data() + static_cast<std::size_t>((y % cell) * cell + x % cell) * n;
      std::int32_t* to = out + static_cast<std::size_t>(x) * n;
      for (std::size_t c = 0; c < n; ++c)
        if (candidate_inside(x, y, candidates[c], width, height)) to[c] = wrapping_add(to[c], sums[index[c]]);
    }
  });
}

}  // namespace matchboost
