// The crop geometry the stereo border pass relies on (host/stumps/stereo_border.hpp), against
// the reference's own rule: a test is cropped where the common window differs from the
// rectangle (kernels_ref/stumps.cpp, include/stump.inc).

#include "host/stumps/stereo_border.hpp"
#include "kernels_ref/box_sum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace matchboost {
namespace {

GpuStump stump_with_columns(int x0, int x1) {
  GpuStump s{};
  s.x0 = x0, s.y0 = 0, s.x1 = x1, s.y1 = 1;
  return s;
}

// Cropped by the reference's rule: the common window on one row loses columns.
bool reference_cropped(const GpuStump& s, int x, int x2, int width) {
  const box::BoxRect w = box::common_window(x, 0, x2, 0, box::BoxRect{s.x0, 0, s.x1, 1}, width, 1);
  return w.x0 != s.x0 || w.x1 != s.x1;
}

TEST(StereoBorder, ExtentsSayExactlyWhichTestsAreCropped) {
  std::mt19937 random(5);
  std::uniform_int_distribution<int> offset(-30, 30), size(1, 30);
  for (int width : {1, 7, 40, 113}) {
    for (int trial = 0; trial < 200; ++trial) {
      const int x0 = offset(random);
      const GpuStump s = stump_with_columns(x0, x0 + size(random));
      const int left = left_crop_extent(s), right = right_crop_extent(s);
      for (int x = 0; x < width; ++x)
        for (int x2 = 0; x2 < width; ++x2)
          ASSERT_EQ(reference_cropped(s, x, x2, width), std::min(x, x2) < left || std::max(x, x2) >= width - right)
              << "rectangle [" << s.x0 << ", " << s.x1 << ") at " << x << ", " << x2 << " on " << width;
    }
  }
}

TEST(StereoBorder, RectanglesWithoutColumnsHaveNoExtentAndZonesAreCapped) {
  EXPECT_EQ(left_crop_extent(stump_with_columns(-5, -5)), 0);
  EXPECT_EQ(right_crop_extent(stump_with_columns(9, 3)), 0);
  const std::vector<GpuStump> block{stump_with_columns(-3, 2), stump_with_columns(-40, 50), stump_with_columns(1, 6)};
  const BorderZone zone = border_zone(block, 20);
  EXPECT_EQ(zone.left, 20);   // 40, capped at the width
  EXPECT_EQ(zone.right, 20);  // 49, capped
  EXPECT_EQ(border_zone(std::vector<GpuStump>{stump_with_columns(2, 1)}, 20).left, 0);
}

TEST(StereoBorder, SortsPutTheStumpsCroppedAtADistanceFirst) {
  std::vector<GpuStump> block;
  for (int x0 : {-2, 5, -9, 0, -9, -4}) block.push_back(stump_with_columns(x0, x0 + 4));
  block[4].a = 1;  // tells the two -9 apart: ties keep their order
  std::vector<GpuStump> by_left = block;
  sort_by_left_crop_extent(by_left);
  std::vector<int> lefts;
  for (const GpuStump& s : by_left) lefts.push_back(left_crop_extent(s));
  EXPECT_EQ(lefts, (std::vector<int>{9, 9, 4, 2, 0, 0}));
  EXPECT_EQ(by_left[0].a, 0);
  EXPECT_EQ(by_left[1].a, 1);
  std::vector<GpuStump> by_right = block;
  sort_by_right_crop_extent(by_right);
  for (std::size_t i = 1; i < by_right.size(); ++i)
    EXPECT_GE(right_crop_extent(by_right[i - 1]), right_crop_extent(by_right[i]));
}

}  // namespace
}  // namespace matchboost
