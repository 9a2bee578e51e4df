#include "host/sgm/sgm_fast.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <stdexcept>

namespace matchboost {

namespace {

// Every L is at most 255 + P2 <= 8191, so this stands for "no neighbour" beyond the ends
// of a pixel's labels, and with P1 (<= 7936) added it still fits int16.
constexpr std::int16_t kBeyond = 16383;

// Where a path enters the image: L is the cost itself. Returns its smallest L.
[[gnu::always_inline]] inline std::int16_t start_run(const std::uint8_t* c, std::int16_t* l, int n) {
  std::int16_t lowest = kBeyond;
  for (int k = 0; k < n; ++k) {
    l[k] = c[k];
    lowest = std::min(lowest, l[k]);
  }
  return lowest;
}

// A stereo pixel's labels: one run of D, padded by a kBeyond either side, so that the
// neighbours d - 1 and d + 1 are plain loads. Branch-free over the disparities, so the
// compiler keeps them in SIMD lanes.
struct LabelRun {
  int count;
  std::size_t size() const { return static_cast<std::size_t>(count); }
  std::size_t stride() const { return static_cast<std::size_t>(count) + 2; }
  std::int16_t start(const std::uint8_t* c, std::int16_t* block) const { return start_run(c, block + 1, count); }
  // One pixel's L from its predecessor's block `lp` and smallest L; returns this pixel's
  // smallest, which its successor needs.
  [[gnu::always_inline]] std::int16_t step(const std::uint8_t* c, const std::int16_t* lp, std::int16_t lowest,
                                           std::int16_t* l, int p1, int p2) const {
    ++lp, ++l;
    const auto cap = static_cast<std::int16_t>(lowest + p2), small = static_cast<std::int16_t>(p1);
    std::int16_t next_lowest = kBeyond;
    for (int k = 0; k < count; ++k) {
      const auto jump = static_cast<std::int16_t>(std::min(lp[k - 1], lp[k + 1]) + small);
      l[k] = static_cast<std::int16_t>(c[k] + std::min(std::min(lp[k], cap), jump) - lowest);
      next_lowest = std::min(next_lowest, l[k]);
    }
    return next_lowest;
  }
  [[gnu::always_inline]] void store_sum(std::uint16_t* s, const std::int16_t* a, const std::int16_t* b,
                                        const std::int16_t* c, const std::int16_t* d) const {
    for (int k = 0; k < count; ++k)
      s[k] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(a[k + 1]) + static_cast<std::uint16_t>(b[k + 1]) +
                                        static_cast<std::uint16_t>(c[k + 1]) + static_cast<std::uint16_t>(d[k + 1]));
  }
};

// Flow's labels, a grid `columns` x `rows`, each pixel's block padded by a kBeyond frame
// ((rows + 2) x (columns + 2)). A label's grid neighbours cost P1; the least of them,
// taken with the label itself (which changes nothing: lp[k] + P1 >= lp[k]), is the
// minimum over a 3 x 3 window: over three columns of each padded row first, then over
// three of those rows.
struct LabelGrid {
  int columns, rows;
  std::int16_t* window_rows;  // (rows + 2) x columns scratch, one per sweep
  std::size_t size() const { return static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows); }
  std::size_t padded_columns() const { return static_cast<std::size_t>(columns) + 2; }
  std::size_t stride() const { return (static_cast<std::size_t>(rows) + 2) * padded_columns(); }
  std::size_t interior(int row) const { return (static_cast<std::size_t>(row) + 1) * padded_columns() + 1; }
  std::int16_t start(const std::uint8_t* c, std::int16_t* block) const {
    std::int16_t lowest = kBeyond;
    for (int r = 0; r < rows; ++r)
      lowest = std::min(lowest, start_run(c + static_cast<std::size_t>(r) * static_cast<std::size_t>(columns),
                                          block + interior(r), columns));
    return lowest;
  }
  [[gnu::always_inline]] std::int16_t step(const std::uint8_t* c, const std::int16_t* lp, std::int16_t lowest,
                                           std::int16_t* l, int p1, int p2) const {
    const auto C = static_cast<std::size_t>(columns);
    for (int r = 0; r < rows + 2; ++r) {
      const std::int16_t* in = lp + static_cast<std::size_t>(r) * padded_columns();
      std::int16_t* out = window_rows + static_cast<std::size_t>(r) * C;
      for (std::size_t k = 0; k < C; ++k) out[k] = std::min(std::min(in[k], in[k + 1]), in[k + 2]);
    }
    const auto cap = static_cast<std::int16_t>(lowest + p2), small = static_cast<std::int16_t>(p1);
    std::int16_t next_lowest = kBeyond;
    for (int r = 0; r < rows; ++r) {
      const std::int16_t* above = window_rows + static_cast<std::size_t>(r) * C;
      const std::int16_t* centre = lp + interior(r);
      const std::uint8_t* cr = c + static_cast<std::size_t>(r) * C;
      std::int16_t* lr = l + interior(r);
      for (std::size_t k = 0; k < C; ++k) {
        const auto jump = static_cast<std::int16_t>(std::min(std::min(above[k], above[k + C]), above[k + 2 * C]) + small);
        lr[k] = static_cast<std::int16_t>(cr[k] + std::min(std::min(centre[k], cap), jump) - lowest);
        next_lowest = std::min(next_lowest, lr[k]);
      }
    }
    return next_lowest;
  }
  [[gnu::always_inline]] void store_sum(std::uint16_t* s, const std::int16_t* a, const std::int16_t* b,
                                        const std::int16_t* c, const std::int16_t* d) const {
    for (int r = 0; r < rows; ++r) {
      const std::size_t i = interior(r);
      std::uint16_t* sr = s + static_cast<std::size_t>(r) * static_cast<std::size_t>(columns);
      for (int k = 0; k < columns; ++k) {
        const std::size_t j = i + static_cast<std::size_t>(k);
        sr[k] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(a[j]) + static_cast<std::uint16_t>(b[j]) +
                                           static_cast<std::uint16_t>(c[j]) + static_cast<std::uint16_t>(d[j]));
      }
    }
  }
};

// The L of one path at one row: every pixel's padded block and its smallest L.
struct PathRow {
  std::vector<std::int16_t> l;
  std::vector<std::int16_t> lowest;
  PathRow(int width, std::size_t stride)
      : l(static_cast<std::size_t>(width) * stride, kBeyond), lowest(static_cast<std::size_t>(width)) {}
};

// One sweep over the rows in direction sy (+1: top to bottom, -1: bottom to top) that
// carries the four paths whose predecessor lies on the row before or, for the horizontal
// one, before on the same row: (sy, 0), (0, sy), (sy, sy) and (-sy, sy). Each pixel's four
// L are summed and stored into `sum` once, so the volume is read and written once per
// sweep instead of once per path.
template <typename Labels>
[[gnu::always_inline]] inline void sweep(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                         int width, int height, const Labels& labels, const SgmParams& params,
                                         int sy, std::uint16_t* sum) {
  const std::size_t stride = labels.stride(), n = labels.size();
  const auto at = [&](int x) { return static_cast<std::size_t>(x) * stride; };
  // The three paths from the row before, predecessor at x - dx: vertical, then the diagonals.
  constexpr int kRowPaths = 3;
  const std::array<int, kRowPaths> dx = {0, sy, -sy};
  std::array<PathRow, kRowPaths> previous{PathRow(width, stride), PathRow(width, stride), PathRow(width, stride)};
  std::array<PathRow, kRowPaths> current = previous;
  std::vector<std::int16_t> horizontal(2 * stride, kBeyond);  // this pixel's and its predecessor's L
  const auto p2_at = [&](std::size_t p, std::size_t q) {
    const int intensity_step = std::abs(static_cast<int>(grey[p]) - static_cast<int>(grey[q]));
    return std::max(params.p1, params.p2 / std::max(1, intensity_step));
  };
  for (int step_y = 0; step_y < height; ++step_y) {
    const int y = sy > 0 ? step_y : height - 1 - step_y;
    const int py = y - sy;
    const bool first_row = py < 0 || py >= height;
    std::int16_t h_lowest = 0;
    for (int step_x = 0; step_x < width; ++step_x) {
      const int x = sy > 0 ? step_x : width - 1 - step_x;
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      const std::uint8_t* c = cost.data() + p * n;
      // Horizontal, predecessor at x - sy on this row.
      std::int16_t* lh = horizontal.data() + static_cast<std::size_t>(step_x % 2) * stride;
      if (step_x == 0) {
        h_lowest = labels.start(c, lh);
      } else {
        const std::int16_t* lp = horizontal.data() + static_cast<std::size_t>((step_x + 1) % 2) * stride;
        h_lowest = labels.step(c, lp, h_lowest, lh, params.p1, p2_at(p, sy > 0 ? p - 1 : p + 1));
      }
      std::array<std::int16_t*, kRowPaths> l{};
      for (std::size_t r = 0; r < kRowPaths; ++r) {
        l[r] = current[r].l.data() + at(x);
        std::int16_t& lowest = current[r].lowest[static_cast<std::size_t>(x)];
        const int px = x - dx[r];
        if (first_row || px < 0 || px >= width) {
          lowest = labels.start(c, l[r]);
          continue;
        }
        const PathRow& before = previous[r];
        const std::size_t q = static_cast<std::size_t>(py) * static_cast<std::size_t>(width) + static_cast<std::size_t>(px);
        lowest = labels.step(c, before.l.data() + at(px), before.lowest[static_cast<std::size_t>(px)], l[r], params.p1,
                             p2_at(p, q));
      }
      labels.store_sum(sum + p * n, lh, l[0], l[1], l[2]);
    }
    std::swap(previous, current);
  }
}

// One sweep, compiled twice.
template <typename Labels>
void sweep_baseline(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                    const Labels& labels, const SgmParams& params, int sy, std::uint16_t* sum) {
  sweep(cost, grey, width, height, labels, params, sy, sum);
}
template <typename Labels>
[[gnu::target("avx2")]] void sweep_avx2(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                        int width, int height, const Labels& labels, const SgmParams& params,
                                        int sy, std::uint16_t* sum) {
  sweep(cost, grey, width, height, labels, params, sy, sum);
}

// Both sweeps, one per thread, each into a volume of its own, then their sum. The sums
// are exact integers below 2^16 (kernels_ref/sgm.hpp), so adding the two halves in any
// order gives the reference's S. `make_labels(sweep)` gives each sweep its labels.
template <typename MakeLabels>
SgmSums two_sweeps(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                   const SgmParams& params, FastCpuKernel kernel, const MakeLabels& make_labels) {
  const bool avx2 = use_avx2(kernel);
  SgmSums downward(cost.size()), upward(cost.size());
  parallel_for(0, 2, [&](std::ptrdiff_t i) {
    const int sy = i == 0 ? 1 : -1;
    std::uint16_t* sum = (i == 0 ? downward : upward).data();
    const auto labels = make_labels(i);
    if (avx2)
      sweep_avx2(cost, grey, width, height, labels, params, sy, sum);
    else
      sweep_baseline(cost, grey, width, height, labels, params, sy, sum);
  });
  const auto n = static_cast<std::ptrdiff_t>(cost.size());
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>(worker_count());
  parallel_for(0, blocks, [&](std::ptrdiff_t b) {
    for (std::ptrdiff_t i = n * b / blocks; i < n * (b + 1) / blocks; ++i)
      downward[static_cast<std::size_t>(i)] =
          static_cast<std::uint16_t>(downward[static_cast<std::size_t>(i)] + upward[static_cast<std::size_t>(i)]);
  });
  return downward;
}

}  // namespace

SgmSums sgm_aggregate_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                           int height, int disparities, const SgmParams& params, FastCpuKernel kernel) {
  check_sgm_input(cost, grey, width, height, disparities, params);
  return two_sweeps(cost, grey, width, height, params, kernel,
                    [&](std::ptrdiff_t) { return LabelRun{disparities}; });
}

SgmSums sgm_aggregate_grid_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                                int height, SgmLabelGrid grid, const SgmParams& params, FastCpuKernel kernel) {
  if (grid.columns < 1 || grid.rows < 1) throw std::invalid_argument("SGM: the label grid needs at least one label");
  check_sgm_input(cost, grey, width, height, grid.columns * grid.rows, params);
  // Each sweep's scratch for the window minima.
  std::array<std::vector<std::int16_t>, 2> window_rows;
  for (auto& w : window_rows) w.resize((static_cast<std::size_t>(grid.rows) + 2) * static_cast<std::size_t>(grid.columns));
  return two_sweeps(cost, grey, width, height, params, kernel, [&](std::ptrdiff_t i) {
    return LabelGrid{grid.columns, grid.rows, window_rows[static_cast<std::size_t>(i)].data()};
  });
}

}  // namespace matchboost
