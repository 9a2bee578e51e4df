#pragma once
// Semi-global matching (Hirschmüller, PAMI 2008), the reference of the stage: an 8-bit
// cost volume aggregated along 8 straight paths by the integer min-plus recurrence
//
//   L_r(p, d) = C(p, d) + min(L_r(p-r, d), L_r(p-r, d-1) + P1, L_r(p-r, d+1) + P1,
//                             min_k L_r(p-r, k) + P2(p, r)) - min_k L_r(p-r, k),
//
// L_r(p, d) = C(p, d) where p - r leaves the image, and S(p, d) = sum over r of L_r.
// P2 is adapted to the intensity step along the path, as Hirschmüller proposes:
// P2(p, r) = max(P1, P2 / max(1, |I(p) - I(p-r)|)) (integer division). Every L_r is at
// most max C + P2 and S at most 8 (max C + P2), which fits uint16 for P2 <= 7936.
// Integer arithmetic throughout, so a device kernel can equal it bit for bit.
//
// Layout: cost and S at [(y * width + x) * disparities + k], as the stump volume.
#include "util/huge_pages.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

struct SgmParams {
  int p1 = 10;   // a step of one disparity
  int p2 = 120;  // a larger step, before the adaptation to the intensity step
};

// The 8 path directions (dx, dy): horizontal, vertical, both diagonals, both ways; the
// order in which every implementation sums them.
struct SgmDirection {
  int dx, dy;
};
inline constexpr int kSgmPaths = 8;
inline constexpr std::array<SgmDirection, kSgmPaths> kSgmDirections = {
    {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}}};

// S, the sums of every implementation: a volume, so on huge pages (util/huge_pages.hpp).
using SgmSums = LargeBuffer<std::uint16_t>;

// S, the cost summed over the 8 paths. `grey`: the left image's intensities (width x
// height), for P2's adaptation. std::invalid_argument for sizes that disagree, P1 < 0,
// P2 < P1 or P2 > 7936.
SgmSums sgm_aggregate(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                      int disparities, const SgmParams& params);

// Labels on a grid `columns` wide and `rows` high, row-major (optical flow's candidate
// vectors, host/pipeline/matcher.hpp flow_candidates: rows of dx for each dy).
struct SgmLabelGrid {
  int columns = 1, rows = 1;
};

// The same recurrence over a label grid: P1 is paid to a label's eight grid neighbours
// (one step in x, in y or both), P2 to any other label. With one row it is sgm_aggregate.
// std::invalid_argument as sgm_aggregate, or for an empty grid.
SgmSums sgm_aggregate_grid(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                           int height, SgmLabelGrid grid, const SgmParams& params);

// The checks sgm_aggregate (and every other implementation) makes first.
void check_sgm_input(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                     int disparities, const SgmParams& params);

}  // namespace matchboost
