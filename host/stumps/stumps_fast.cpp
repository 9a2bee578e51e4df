#include "host/stumps/stumps_fast.hpp"

#include "kernels_ref/cell_candidates.hpp"
#include "util/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost {

namespace {

// float(box sum) of rectangle r at the grid positions of rows [row_lo, row_hi] where r
// lies wholly inside the grid (other entries unused): the only sums an uncropped stump
// needs.
void interior_box_sums(std::span<const std::uint32_t> plane, int gw, int gh, box::BoxRect r, int row_lo, int row_hi,
                       std::vector<float>& out) {
  out.resize(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
  for (int py = std::max({0, -r.y0, row_lo}); py <= std::min({gh - 1, gh - r.y1, row_hi}); ++py)
    for (int px = std::max(0, -r.x0); px <= std::min(gw - 1, gw - r.x1); ++px)
      out[static_cast<std::size_t>(py) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(px)] =
          static_cast<float>(box::box_sum(plane, gw, box::box_at(px, py, r, gw, gh)));
}

// Bags of words: the stumps once per cell and cell offset, as a cell-1 problem on the
// grid, then copied to the pixels (kernels_ref/cell_candidates.hpp).
void accumulate_by_cells(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                         std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                         std::span<std::int32_t> acc, FastCpuKernel kernel) {
  const IntegralShape& shape = planes.image1->shape;
  const int cell = planes.cell, gw = shape.grid_width(), gh = shape.grid_height();
  if (gw != (width + cell - 1) / cell || gh != (height + cell - 1) / cell)
    throw std::invalid_argument("stumps: the integral images' grid does not cover the image in cells of " + std::to_string(cell));
  if (row_begin == row_end) return;
  const CellCandidates cells = cell_candidates(candidates, cell);
  const int cell_row_begin = row_begin / cell, cell_row_end = (row_end - 1) / cell + 1;
  std::vector<std::int32_t> sums(static_cast<std::size_t>(cell_row_end - cell_row_begin) * static_cast<std::size_t>(gw) *
                                 cells.offsets.size());
  accumulate_stumps_fast({planes.image1, planes.image2, 1}, gw, gh, stumps, cells.offsets, cell_row_begin, cell_row_end,
                         sums, kernel);
  add_cell_sums(cells, candidates, width, height, gw, row_begin, row_end, cell_row_begin, sums, acc);
}

}  // namespace

void accumulate_stumps_fast(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                            std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                            std::span<std::int32_t> acc, FastCpuKernel kernel) {
  check_stump_inputs(planes, width, height, stumps, candidates, row_begin, row_end, acc);
  const IntegralShape& shape = planes.image1->shape;
  if (planes.cell > 1) {
    accumulate_by_cells(planes, width, height, stumps, candidates, row_begin, row_end, acc, kernel);
    return;
  }
  const std::size_t per_row = static_cast<std::size_t>(width) * candidates.size();

  // From here on the grid is the pixels (cell 1).
  const int gw = shape.grid_width(), gh = shape.grid_height();
  const std::size_t n = candidates.size();
  int dy_min = 0, dy_max = 0;
  for (const CandidateOffset& o : candidates) {
    dy_min = std::min(dy_min, o.dy);
    dy_max = std::max(dy_max, o.dy);
  }
  int d_min = 0;
  if (is_stereo_range(candidates, d_min)) {
    accumulate_stumps_fast_stereo(planes, width, height, stumps, d_min, static_cast<int>(n), row_begin, row_end, acc, kernel);
    return;
  }
  // Other candidate sets (flow, change): per stump, tables of box sums over the rows a
  // worker reads, the uncropped test from them, the reference's rule elsewhere.
  // Stumps in parallel would race on the accumulator; each worker takes whole rows
  // instead and walks every stump, with its own tables.
  const int workers = static_cast<int>(std::min<unsigned>(worker_count(), static_cast<unsigned>(std::max(1, row_end - row_begin))));
  parallel_for(0, workers, [&](std::ptrdiff_t worker) {
    const int lo = row_begin + (row_end - row_begin) * static_cast<int>(worker) / workers;
    const int hi = row_begin + (row_end - row_begin) * (static_cast<int>(worker) + 1) / workers;
    if (lo >= hi) return;
    // Grid rows this worker reads in each image.
    const int rows1_lo = lo, rows1_hi = hi - 1;
    const int rows2_lo = std::max(0, lo + dy_min), rows2_hi = std::min(height - 1, hi - 1 + dy_max);
    std::vector<float> sums1, sums2;
    for (const StumpSpec& s : stumps) {
      const auto plane1 = planes.image1->plane(static_cast<int>(s.channel));
      const auto plane2 = planes.image2->plane(static_cast<int>(s.channel));
      interior_box_sums(plane1, gw, gh, s.rect, rows1_lo, rows1_hi, sums1);
      interior_box_sums(plane2, gw, gh, s.rect, rows2_lo, rows2_hi, sums2);
      // The uncropped test, exactly as stump_value evaluates it for area = |r|.
      const float threshold = s.threshold * static_cast<float>((s.rect.x1 - s.rect.x0) * (s.rect.y1 - s.rect.y0));
      const std::int32_t fired = wrapping_add(s.a, s.b);
      const int x_lo = -s.rect.x0, x_hi = gw - s.rect.x1, y_lo = -s.rect.y0, y_hi = gh - s.rect.y1;
      // The reference's evaluation of one candidate, for windows cropped by a border.
      const auto exact = [&](int p1x, int p1y, int p2x, int p2y) {
        const box::BoxRect w = box::common_window(p1x, p1y, p2x, p2y, s.rect, gw, gh);
        if (box::window_is_empty(w)) return s.b;
        const box::Box b1 = box::box_at(p1x, p1y, w, gw, gh), b2 = box::box_at(p2x, p2y, w, gw, gh);
        return box::stump_value(box::box_sum(plane1, gw, b1), box::box_sum(plane2, gw, b2), box::box_area(b1),
                                s.threshold, s.absolute, s.a, s.b);
      };
      for (int y = lo; y < hi; ++y) {
        std::int32_t* out = acc.data() + static_cast<std::size_t>(y - row_begin) * per_row;
        const int p1y = y;
        for (int x = 0; x < width; ++x) {
          const int p1x = x;
          const bool inside1 = p1x >= x_lo && p1x <= x_hi && p1y >= y_lo && p1y <= y_hi;
          const float f1 = sums1[static_cast<std::size_t>(p1y) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(std::clamp(p1x, 0, gw - 1))];
          for (std::size_t c = 0; c < n; ++c) {
            const CandidateOffset o = candidates[c];
            const int x2 = x + o.dx, y2 = y + o.dy;
            if (x2 < 0 || y2 < 0 || x2 >= width || y2 >= height) continue;
            const int p2x = x2, p2y = y2;
            std::int32_t value;
            if (inside1 && p2x >= x_lo && p2x <= x_hi && p2y >= y_lo && p2y <= y_hi) {
              const float f2 = sums2[static_cast<std::size_t>(p2y) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(p2x)];
              const float difference = s.absolute ? std::fabs(f1 - f2) : f1 - f2;
              value = difference > threshold ? fired : s.b;
            } else {
              value = exact(p1x, p1y, p2x, p2y);
            }
            std::int32_t& cell_total = out[static_cast<std::size_t>(x) * n + c];
            cell_total = wrapping_add(cell_total, value);
          }
        }
      }
    }
  });
}

}  // namespace matchboost
