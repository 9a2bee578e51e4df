// Box sums over an integral image: the one definition shared by the GLSL shaders and
// the C++ reference (kernels_ref/box_sum.hpp includes this file, shaders #include it).
// It is written in the common subset of GLSL 4.50 and C++20; the includer defines
// MB_FUNC (`inline` in C++, empty in GLSL) and, in C++, `uint` and `clamp` for int.
//
// Integral image layout (see kernels_ref/integral.hpp): one plane per channel of
// (height + 1) x (width + 1) uint32 values, row-major, with row 0 and column 0 zero, so
// that I(x, y) is the sum of all elements with column < x and row < y. width/height are
// those of the summed grid: image pixels for full-resolution planes, cells for planes
// accumulated on a k x k grid.
//
// Exactness: sums are kept modulo 2^32 (uint wraparound is defined in both languages and
// is associative, so summation order cannot change the result). A box sum computed from
// four corners is therefore the true sum modulo 2^32, and reinterpreting it as int32
// gives the true sum exactly whenever that true sum lies in [-2^31, 2^31). For element
// values bounded by |v| <= V and a box of A elements, A * V < 2^31 suffices; e.g. a
// whole 1241 x 376 KITTI image (A = 466616) is exact for V <= 4602. The integral image
// itself may wrap; only the box's own sum needs to fit.

// A rectangle relative to a pixel (or cell) position p: it covers columns
// [p.x + x0, p.x + x1) and rows [p.y + y0, p.y + y1), half-open, in grid units.
struct BoxRect {
  int x0;
  int y0;
  int x1;
  int y1;
};

// An absolute, already clipped box [x0, x1) x [y0, y1) in grid coordinates with
// 0 <= x0 <= x1 <= width and 0 <= y0 <= y1 <= height. Empty when x0 == x1 or y0 == y1.
struct Box {
  int x0;
  int y0;
  int x1;
  int y1;
};

// The rectangle r placed at (px, py) and clipped to the width x height grid. A rectangle
// entirely outside the grid clips to an empty box (area 0, sum 0).
MB_FUNC Box box_at(int px, int py, BoxRect r, int width, int height) {
  Box b;
  b.x0 = clamp(px + r.x0, 0, width);
  b.y0 = clamp(py + r.y0, 0, height);
  b.x1 = clamp(px + r.x1, b.x0, width);
  b.y1 = clamp(py + r.y1, b.y0, height);
  return b;
}

MB_FUNC int box_area(Box b) {
  return (b.x1 - b.x0) * (b.y1 - b.y0);
}

// Index of I(x, y) inside a plane that starts at `plane_base`, for a grid `width` wide.
MB_FUNC uint integral_index(uint plane_base, int width, int x, int y) {
  return plane_base + uint(y) * uint(width + 1) + uint(x);
}

// The box's sum from the integral image at its four corners (top-left, top-right,
// bottom-left, bottom-right, i.e. I(x0,y0), I(x1,y0), I(x0,y1), I(x1,y1)).
MB_FUNC int box_sum_from_corners(uint top_left, uint top_right, uint bottom_left, uint bottom_right) {
  return int(bottom_right - top_right - bottom_left + top_left);
}

// The sum over box `b` of the integral plane starting at `base`, each corner read by
// `load(index)`: macros because GLSL cannot pass a buffer to a function.
#define MB_BOX_SUM_BY(load, base, width, b)                                              \
  box_sum_from_corners(load(integral_index(base, width, (b).x0, (b).y0)),                \
                       load(integral_index(base, width, (b).x1, (b).y0)),                \
                       load(integral_index(base, width, (b).x0, (b).y1)),                \
                       load(integral_index(base, width, (b).x1, (b).y1)))
// The same from the array `sums`.
#define MB_BOX_SUM(sums, base, width, b)                                                  \
  box_sum_from_corners(sums[integral_index(base, width, (b).x0, (b).y0)],                 \
                       sums[integral_index(base, width, (b).x1, (b).y0)],                 \
                       sums[integral_index(base, width, (b).x0, (b).y1)],                 \
                       sums[integral_index(base, width, (b).x1, (b).y1)])
