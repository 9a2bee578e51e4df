#include "host/sgm/sgm_fast.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>

namespace matchboost {

namespace {

// Every L is at most 255 + P2 <= 8191, so this stands for "no neighbour" beyond both
// ends of a pixel's disparities, and with P1 (<= 7936) added it still fits int16.
constexpr std::int16_t kBeyond = 16383;

// One pixel's L along one path from its predecessor's `lp` (padded: lp[-1] and lp[D] are
// kBeyond) and that predecessor's smallest L; returns this pixel's smallest L, which its
// successor needs. Branch-free over the disparities, so the compiler keeps it in SIMD lanes.
[[gnu::always_inline]] inline std::int16_t step(const std::uint8_t* c, const std::int16_t* lp, std::int16_t lowest, std::int16_t* l, int D,
                         int p1, int p2) {
  const auto cap = static_cast<std::int16_t>(lowest + p2), small = static_cast<std::int16_t>(p1);
  std::int16_t next_lowest = kBeyond;
  for (int k = 0; k < D; ++k) {
    const auto jump = static_cast<std::int16_t>(std::min(lp[k - 1], lp[k + 1]) + small);
    const std::int16_t best = std::min(std::min(lp[k], cap), jump);
    l[k] = static_cast<std::int16_t>(c[k] + best - lowest);
    next_lowest = std::min(next_lowest, l[k]);
  }
  return next_lowest;
}

// Where a path enters the image: L is the cost itself.
[[gnu::always_inline]] inline std::int16_t start(const std::uint8_t* c, std::int16_t* l, int D) {
  std::int16_t lowest = kBeyond;
  for (int k = 0; k < D; ++k) {
    l[k] = c[k];
    lowest = std::min(lowest, l[k]);
  }
  return lowest;
}

// The L of one path at one row: every pixel's L (with a kBeyond either side) and its smallest.
struct PathRow {
  std::vector<std::int16_t> l;
  std::vector<std::int16_t> lowest;
  PathRow(int width, std::size_t stride) : l(static_cast<std::size_t>(width) * stride, kBeyond), lowest(static_cast<std::size_t>(width)) {}
};

// One sweep over the rows in direction sy (+1: top to bottom, -1: bottom to top) that
// carries the four paths whose predecessor lies on the row before or, for the horizontal
// one, before on the same row: (sy, 0), (0, sy), (sy, sy) and (-sy, sy). Each pixel's four
// L are summed and stored into `sum` once, so the volume is read and written once per
// sweep instead of once per path; that traffic, not the arithmetic, bounds the per-path
// version.
[[gnu::always_inline]] inline void sweep(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height, int D,
                  const SgmParams& params, int sy, std::uint16_t* sum) {
  const auto stride = static_cast<std::size_t>(D) + 2;
  const auto at = [&](int x) { return static_cast<std::size_t>(x) * stride + 1; };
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
      const std::uint8_t* c = cost.data() + p * static_cast<std::size_t>(D);
      // Horizontal, predecessor at x - sy on this row.
      std::int16_t* lh = horizontal.data() + static_cast<std::size_t>(step_x % 2) * stride + 1;
      if (step_x == 0) {
        h_lowest = start(c, lh, D);
      } else {
        const std::int16_t* lp = horizontal.data() + static_cast<std::size_t>((step_x + 1) % 2) * stride + 1;
        h_lowest = step(c, lp, h_lowest, lh, D, params.p1, p2_at(p, sy > 0 ? p - 1 : p + 1));
      }
      std::array<std::int16_t*, kRowPaths> l{};
      for (int r = 0; r < kRowPaths; ++r) {
        l[static_cast<std::size_t>(r)] = current[static_cast<std::size_t>(r)].l.data() + at(x);
        std::int16_t& lowest = current[static_cast<std::size_t>(r)].lowest[static_cast<std::size_t>(x)];
        const int px = x - dx[static_cast<std::size_t>(r)];
        if (first_row || px < 0 || px >= width) {
          lowest = start(c, l[static_cast<std::size_t>(r)], D);
          continue;
        }
        const PathRow& before = previous[static_cast<std::size_t>(r)];
        const std::size_t q = static_cast<std::size_t>(py) * static_cast<std::size_t>(width) + static_cast<std::size_t>(px);
        lowest = step(c, before.l.data() + at(px), before.lowest[static_cast<std::size_t>(px)],
                      l[static_cast<std::size_t>(r)], D, params.p1, p2_at(p, q));
      }
      std::uint16_t* s = sum + p * static_cast<std::size_t>(D);
      for (int k = 0; k < D; ++k)
        s[k] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(lh[k]) + static_cast<std::uint16_t>(l[0][k]) +
                                          static_cast<std::uint16_t>(l[1][k]) + static_cast<std::uint16_t>(l[2][k]));
    }
    std::swap(previous, current);
  }
}

// One sweep, compiled twice.
void sweep_baseline(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                     int D, const SgmParams& params, int sy, std::uint16_t* sum) {
  sweep(cost, grey, width, height, D, params, sy, sum);
}
[[gnu::target("avx2")]] void sweep_avx2(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                         int width, int height, int D, const SgmParams& params, int sy,
                                         std::uint16_t* sum) {
  sweep(cost, grey, width, height, D, params, sy, sum);
}

}  // namespace

SgmSums sgm_aggregate_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                              int width, int height, int disparities, const SgmParams& params,
                                              FastCpuKernel kernel) {
  check_sgm_input(cost, grey, width, height, disparities, params);
  const bool avx2 = use_avx2(kernel);
  // The two sweeps are independent: one per thread, each into a volume of its own.
  SgmSums downward(cost.size()), upward(cost.size());
  parallel_for(0, 2, [&](std::ptrdiff_t i) {
    const int sy = i == 0 ? 1 : -1;
    std::uint16_t* sum = (i == 0 ? downward : upward).data();
    if (avx2)
      sweep_avx2(cost, grey, width, height, disparities, params, sy, sum);
    else
      sweep_baseline(cost, grey, width, height, disparities, params, sy, sum);
  });
  // The sums are exact integers below 2^16 (kernels_ref/sgm.hpp), so adding the two
  // halves in any order gives the reference's S.
  const auto n = static_cast<std::ptrdiff_t>(cost.size());
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>(worker_count());
  parallel_for(0, blocks, [&](std::ptrdiff_t b) {
    for (std::ptrdiff_t i = n * b / blocks; i < n * (b + 1) / blocks; ++i)
      downward[static_cast<std::size_t>(i)] =
          static_cast<std::uint16_t>(downward[static_cast<std::size_t>(i)] + upward[static_cast<std::size_t>(i)]);
  });
  return downward;
}

}  // namespace matchboost
