// One decision stump of the matching classifier on one candidate pair (x1 in image 1,
// x2 in image 2): the single definition shared by shaders/stumps/stumps.comp and the C++
// reference (kernels_ref/stumps.hpp includes this file). Written in the common subset
// of GLSL 4.50 and C++20, like box_sum.inc, which must be included first.
//
// h = a * [mean1 - mean2 > theta] + b over the rectangle r placed at both positions
// (grid units: cells for bags of words, pixels for the average features). Edge rule
// (paper, "Implementation details"): both rectangles are cropped to their common
// window, the part of r that lies inside the grid at both positions, so their areas are
// equal. With S1, S2 the exact box sums over that window and A its area, the test
// mean1 - mean2 > theta is evaluated as float(S1) - float(S2) > threshold * float(A),
// threshold = theta in integral units: every operation is one correctly rounded IEEE
// float operation (Vulkan requires that of conversion, subtraction and multiplication),
// nothing can be fused, so every device and the reference get the same bit. An
// absolute stump tests |float(S1) - float(S2)| instead (abs is exact). An empty common
// window (the rectangle misses the grid at one of the positions) gives b.

// The common window of r at grid positions p1 and p2, relative to the positions.
MB_FUNC BoxRect common_window(int p1x, int p1y, int p2x, int p2y, BoxRect r, int width, int height) {
  BoxRect w;
  w.x0 = max(r.x0, max(-p1x, -p2x));
  w.y0 = max(r.y0, max(-p1y, -p2y));
  w.x1 = min(r.x1, min(width - p1x, width - p2x));
  w.y1 = min(r.y1, min(height - p1y, height - p2y));
  return w;
}

MB_FUNC bool window_is_empty(BoxRect w) {
  return w.x0 >= w.x1 || w.y0 >= w.y1;
}

// The difference the stump compares with its threshold, given the two box sums.
MB_FUNC float stump_difference(int sum1, int sum2, bool absolute) {
  const float difference = float(sum1) - float(sum2);
  return absolute ? abs(difference) : difference;
}

// The stump's value given the two box sums over the common window of area `area`.
MB_FUNC int stump_value(int sum1, int sum2, int area, float threshold, bool absolute, int a, int b) {
  if (area == 0) return b;
  return stump_difference(sum1, sum2, absolute) > threshold * float(area) ? a + b : b;
}
