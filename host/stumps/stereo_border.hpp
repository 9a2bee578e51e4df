#pragma once
// How the stereo passes find the tests whose rectangle the image border crops
// (shaders/stumps/stumps_stereo_border.comp). On a grid W positions wide, a stump's rectangle
// [x0, x1) is uncropped at the positions [max(0, -x0), min(W - 1, W - x1)]: its left
// extent is max(0, -x0), its right extent max(0, x1 - 1), and a test at (x, x2) is
// cropped exactly when min(x, x2) < left extent or max(x, x2) >= W - right extent. With
// a block's stumps sorted by each extent, largest first, the stumps cropped at a given
// distance from a border are a prefix of that order.

#include "host/stumps/stump_groups.hpp"

#include <span>

namespace matchboost {

int left_crop_extent(const GpuStump& stump);
int right_crop_extent(const GpuStump& stump);

// The largest extents of a block on a `width`-wide grid (capped at the width): the
// bands of positions in which its cropped tests lie.
struct BorderZone {
  int left = 0, right = 0;
};
BorderZone border_zone(std::span<const GpuStump> block, int width);

// Largest extent first; ties keep their order.
void sort_by_left_crop_extent(std::span<GpuStump> block);
void sort_by_right_crop_extent(std::span<GpuStump> block);

}  // namespace matchboost
