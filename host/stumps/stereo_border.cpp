#include "host/stumps/stereo_border.hpp"

#include <algorithm>

namespace matchboost {

namespace {

// A rectangle with no columns has an empty common window everywhere: nothing to crop.
bool has_columns(const GpuStump& s) { return s.x0 < s.x1; }

template <typename Extent>
void sort_descending(std::span<GpuStump> block, Extent extent) {
  std::stable_sort(block.begin(), block.end(), [&](const GpuStump& a, const GpuStump& b) { return extent(a) > extent(b); });
}

}  // namespace

int left_crop_extent(const GpuStump& stump) { return has_columns(stump) ? std::max(0, -stump.x0) : 0; }

int right_crop_extent(const GpuStump& stump) { return has_columns(stump) ? std::max(0, stump.x1 - 1) : 0; }

BorderZone border_zone(std::span<const GpuStump> block, int width) {
  BorderZone zone;
  for (const GpuStump& s : block) {
    zone.left = std::max(zone.left, std::min(width, left_crop_extent(s)));
    zone.right = std::max(zone.right, std::min(width, right_crop_extent(s)));
  }
  return zone;
}

void sort_by_left_crop_extent(std::span<GpuStump> block) { sort_descending(block, left_crop_extent); }

void sort_by_right_crop_extent(std::span<GpuStump> block) { sort_descending(block, right_crop_extent); }

}  // namespace matchboost
