#include "host/sgm/sgm_fast.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <cstdlib>

namespace matchboost {

namespace {

// Every L is at most 255 + P2 <= 8191, so this stands for "no neighbour" beyond both
// ends of a pixel's disparities, and with P1 (<= 7936) added it still fits int16.
constexpr std::int16_t kBeyond = 16383;

// One pixel's L from its predecessor's `lp` (padded: lp[-1] and lp[D] are kBeyond), added
// to the sum. Branch-free over the disparities, so the compiler keeps it in SIMD lanes.
inline void step(const std::uint8_t* c, const std::int16_t* lp, std::int16_t* l, std::uint16_t* s, int D, int p1,
                 int p2) {
  std::int16_t lowest = kBeyond;
  for (int k = 0; k < D; ++k) lowest = std::min(lowest, lp[k]);
  const auto cap = static_cast<std::int16_t>(lowest + p2), small = static_cast<std::int16_t>(p1);
  for (int k = 0; k < D; ++k) {
    const auto jump = static_cast<std::int16_t>(std::min(lp[k - 1], lp[k + 1]) + small);
    const std::int16_t best = std::min(std::min(lp[k], cap), jump);
    l[k] = static_cast<std::int16_t>(c[k] + best - lowest);
    s[k] = static_cast<std::uint16_t>(s[k] + l[k]);
  }
}

inline void start(const std::uint8_t* c, std::int16_t* l, std::uint16_t* s, int D) {
  for (int k = 0; k < D; ++k) {
    l[k] = c[k];
    s[k] = static_cast<std::uint16_t>(s[k] + c[k]);
  }
}

// One direction added to `sum`, in the reference's visiting order.
inline void aggregate_path(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                           int D, const SgmParams& params, SgmDirection r, std::uint16_t* sum) {
  const auto stride = static_cast<std::size_t>(D) + 2;  // a pixel's L with a kBeyond either side
  std::vector<std::int16_t> previous(static_cast<std::size_t>(width) * stride, kBeyond), current(previous);
  for (int step_y = 0; step_y < height; ++step_y) {
    const int y = r.dy >= 0 ? step_y : height - 1 - step_y;
    for (int step_x = 0; step_x < width; ++step_x) {
      const int x = r.dx >= 0 ? step_x : width - 1 - step_x;
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      const std::uint8_t* c = cost.data() + p * static_cast<std::size_t>(D);
      std::int16_t* l = current.data() + static_cast<std::size_t>(x) * stride + 1;
      std::uint16_t* s = sum + p * static_cast<std::size_t>(D);
      const int px = x - r.dx, py = y - r.dy;
      if (px < 0 || px >= width || py < 0 || py >= height) {
        start(c, l, s, D);
        continue;
      }
      const std::int16_t* lp = (r.dy == 0 ? current.data() : previous.data()) + static_cast<std::size_t>(px) * stride + 1;
      const int intensity_step =
          std::abs(static_cast<int>(grey[p]) -
                   static_cast<int>(grey[static_cast<std::size_t>(py) * static_cast<std::size_t>(width) +
                                         static_cast<std::size_t>(px)]));
      step(c, lp, l, s, D, params.p1, std::max(params.p1, params.p2 / std::max(1, intensity_step)));
    }
    std::swap(previous, current);
  }
}

// The paths [first, last) of kSgmDirections into `sum`, compiled twice.
void paths_baseline(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height, int D,
                    const SgmParams& params, std::size_t first, std::size_t last, std::uint16_t* sum) {
  for (std::size_t i = first; i < last; ++i) aggregate_path(cost, grey, width, height, D, params, kSgmDirections[i], sum);
}
[[gnu::target("avx2")]] void paths_avx2(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                        int width, int height, int D, const SgmParams& params, std::size_t first,
                                        std::size_t last, std::uint16_t* sum) {
  for (std::size_t i = first; i < last; ++i) aggregate_path(cost, grey, width, height, D, params, kSgmDirections[i], sum);
}

}  // namespace

std::vector<std::uint16_t> sgm_aggregate_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                              int width, int height, int disparities, const SgmParams& params,
                                              FastCpuKernel kernel) {
  check_sgm_input(cost, grey, width, height, disparities, params);
  const bool avx2 = use_avx2(kernel);
  const std::size_t workers = std::min<std::size_t>(worker_count(), kSgmPaths);
  std::vector<std::vector<std::uint16_t>> partial(workers);
  parallel_for(0, static_cast<std::ptrdiff_t>(workers), [&](std::ptrdiff_t w) {
    const std::size_t first = kSgmPaths * static_cast<std::size_t>(w) / workers,
                      last = kSgmPaths * static_cast<std::size_t>(w + 1) / workers;
    std::vector<std::uint16_t>& sum = partial[static_cast<std::size_t>(w)];
    sum.assign(cost.size(), 0);
    if (avx2)
      paths_avx2(cost, grey, width, height, disparities, params, first, last, sum.data());
    else
      paths_baseline(cost, grey, width, height, disparities, params, first, last, sum.data());
  });
  std::vector<std::uint16_t> total = std::move(partial[0]);
  for (std::size_t w = 1; w < workers; ++w)
    for (std::size_t i = 0; i < total.size(); ++i) total[i] = static_cast<std::uint16_t>(total[i] + partial[w][i]);
  return total;
}

}  // namespace matchboost
