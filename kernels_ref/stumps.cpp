#include "kernels_ref/stumps.hpp"

#include "util/parallel.hpp"

#include <stdexcept>

namespace matchboost {

void check_stump_inputs(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                        std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                        std::span<const std::int32_t> acc) {
  const IntegralShape& shape = planes.image1->shape;
  if (planes.image2->shape.grid_width() != shape.grid_width() || planes.image2->shape.grid_height() != shape.grid_height() ||
      planes.image2->shape.channels != shape.channels)
    throw std::invalid_argument("stumps: the two images' integral images differ in shape");
  if (row_begin < 0 || row_end > height || row_begin > row_end)
    throw std::invalid_argument("stumps: row range outside the image");
  const std::size_t per_row = static_cast<std::size_t>(width) * candidates.size();
  if (acc.size() != static_cast<std::size_t>(row_end - row_begin) * per_row)
    throw std::invalid_argument("stumps: accumulator size does not match rows x width x candidates");
  for (const StumpSpec& s : stumps)
    if (s.channel >= static_cast<std::uint32_t>(shape.channels))
      throw std::out_of_range("stumps: channel " + std::to_string(s.channel) + " of a " +
                              std::to_string(shape.channels) + "-channel representation");
}

void accumulate_stumps_ref(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                           std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                           std::span<std::int32_t> acc) {
  check_stump_inputs(planes, width, height, stumps, candidates, row_begin, row_end, acc);
  const IntegralShape& shape = planes.image1->shape;
  const std::size_t per_row = static_cast<std::size_t>(width) * candidates.size();
  const int gw = shape.grid_width(), gh = shape.grid_height(), cell = planes.cell;
  // Rows are independent: threads change nothing but the time.
  parallel_for(row_begin, row_end, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    std::int32_t* out = acc.data() + static_cast<std::size_t>(y - row_begin) * per_row;
    for (int x = 0; x < width; ++x)
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        const CandidateOffset offset = candidates[c];
        if (!candidate_inside(x, y, offset, width, height)) continue;
        const int p1x = x / cell, p1y = y / cell;
        const int p2x = (x + offset.dx) / cell, p2y = (y + offset.dy) / cell;
        std::int32_t total = 0;
        for (const StumpSpec& s : stumps) {
          const box::BoxRect w = box::common_window(p1x, p1y, p2x, p2y, s.rect, gw, gh);
          if (box::window_is_empty(w)) {
            total = wrapping_add(total, s.b);
            continue;
          }
          const box::Box b1 = box::box_at(p1x, p1y, w, gw, gh), b2 = box::box_at(p2x, p2y, w, gw, gh);
          const int sum1 = box::box_sum(planes.image1->plane(static_cast<int>(s.channel)), gw, b1);
          const int sum2 = box::box_sum(planes.image2->plane(static_cast<int>(s.channel)), gw, b2);
          total = wrapping_add(total, box::stump_value(sum1, sum2, box::box_area(b1), s.threshold, s.absolute, s.a, s.b));
        }
        std::int32_t& cell_total = out[static_cast<std::size_t>(x) * candidates.size() + c];
        cell_total = wrapping_add(cell_total, total);
      }
  });
}

}  // namespace matchboost
