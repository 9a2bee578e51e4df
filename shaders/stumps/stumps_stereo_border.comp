#version 450
#extension GL_GOOGLE_include_directive : require
// Third pass of the stereo stump evaluation: the tests stumps_stereo.comp leaves out,
// those whose rectangle the image border crops at x or at x2 = x - d, where the tables
// do not hold the common window (host/stumps/stereo_border.hpp has the geometry). For a block
// with largest extents `left` and `right`, every cropped test lies where
// min(x, x2) < left (the left band) or max(x, x2) >= W - right (the right band): an
// invocation owns one (band position, candidate) and adds, for every stump whose test
// is cropped there, the stump's a where the reference's test holds
// (kernels_ref/stumps.cpp; the rule is include/stump.inc; b is in stumps_stereo.comp's
// sum). Tests in both bands are taken in the left one. Positions are grid columns, as
// in the other two passes (cell 1). A box over the common window is a difference of two
// column sums C(c) = I(c, y1) - I(c, y0) (its rows are those stump_tables.comp sums
// over, which writes them), two fetches instead of the integral image's four.
//
// Work only where something is cropped: the host binds the block twice, sorted by left
// extent and by right extent, largest first, so the stumps cropped at a band position
// are a prefix of that order and the loop stops after it. (On lavapipe a branch costs
// both of its sides, but a loop runs only while one of its invocations still runs.)

#define MB_FUNC
#include "box_sum.inc"
#include "stump.inc"

layout(local_size_x = 8) in;  // candidates
layout(constant_id = 0) const int BLOCK = 1;  // stumps the uniform buffer holds

#include "stump_struct.inc"

// Read-only inputs as texel and uniform buffers (see stumps_stereo.comp).
layout(std140, binding = 0) uniform ByLeftExtent { Stump by_left[BLOCK]; };
layout(std140, binding = 1) uniform ByRightExtent { Stump by_right[BLOCK]; };
// The column sums of stump_tables.comp, [slot][row - row_begin][image][column].
layout(binding = 2) uniform usamplerBuffer columns;
layout(std430, binding = 3) buffer Accumulator { int acc[]; };  // [row - row_begin][x][candidate]

layout(push_constant) uniform Push {
  int width;  // of the grid
  int height;
  uint stump_count;
  int left;   // the bands, see above
  int right;
  int d_min;
  int candidate_count;
  int row_begin;
  int rows;
} p;

// Where image 1's column sums of the stump start, for this row; image 2's follow.
int column_sums_of(Stump st, int row) {
  return (int(st.slot) * p.rows + row) * 2 * (p.width + 1);
}

// The stump's value minus b on the common window w of the test at (x, x2), which lies
// inside the grid at both positions and whose rows are the tables pass's (both
// positions sit in the same row): each box is a difference of two column sums.
int window_test(Stump st, int x, int x2, BoxRect w, int row) {
  if (window_is_empty(w)) return 0;
  const int row1 = column_sums_of(st, row), row2 = row1 + p.width + 1;
  const int sum1 = int(texelFetch(columns, row1 + x + w.x1).r - texelFetch(columns, row1 + x + w.x0).r);
  const int sum2 = int(texelFetch(columns, row2 + x2 + w.x1).r - texelFetch(columns, row2 + x2 + w.x0).r);
  return stump_value(sum1, sum2, (w.x1 - w.x0) * (w.y1 - w.y0), st.threshold, st.absolute != 0u, st.a, 0);
}

// The same where the test at (x, x2) is cropped, else 0.
int cropped_test(Stump st, int x, int x2, int py, int row) {
  const BoxRect w = common_window(x, py, x2, py, BoxRect(st.x0, st.y0, st.x1, st.y1), p.width, p.height);
  if (w.x0 == st.x0 && w.x1 == st.x1) return 0;  // uncropped at both: stumps_stereo.comp has it
  return window_test(st, x, x2, w, row);
}

// The same for a position of the left band where the left border crops the rectangle at
// the lesser position low = min(x, x2) and nothing crops it on the right: the common
// window is [-low, x1), so the lesser position's box is the columns [0, low + x1), one
// column sum (C(0) = 0), and the greater one's [high - low, high + x1).
int left_cropped_test(Stump st, int low, int high, bool image1_greater, int py, int row) {
  const int y0 = max(st.y0, -py), y1 = min(st.y1, p.height - py);
  if (y0 >= y1 || low + st.x1 <= 0) return 0;  // empty common window
  const int row1 = column_sums_of(st, row), row2 = row1 + p.width + 1;
  const int lesser_row = image1_greater ? row2 : row1, greater_row = image1_greater ? row1 : row2;
  const int lesser = int(texelFetch(columns, lesser_row + low + st.x1).r);
  const int greater = int(texelFetch(columns, greater_row + high + st.x1).r - texelFetch(columns, greater_row + high - low).r);
  return stump_value(image1_greater ? greater : lesser, image1_greater ? lesser : greater, (low + st.x1) * (y1 - y0),
                     st.threshold, st.absolute != 0u, st.a, 0);
}

void main() {
  const int c = int(gl_GlobalInvocationID.x);
  if (c >= p.candidate_count) return;
  const int k = int(gl_GlobalInvocationID.y);
  const int row = int(gl_GlobalInvocationID.z);
  const int d = p.d_min + c;
  // The band position: min(x, x2) = k in the left band, max(x, x2) = W - 1 - (k - left)
  // in the right one.
  const bool in_left = k < p.left;
  const int low = in_left ? k : p.width - 1 - (k - p.left) - abs(d);  // min(x, x2)
  const int high = low + abs(d);                                       // max(x, x2)
  const int x = d >= 0 ? high : low, x2 = x - d;
  if (low < 0 || high >= p.width) return;
  if (!in_left && low < p.left) return;  // in both bands: the left one has it

  const int py = p.row_begin + row;
  int total = 0;
  if (in_left) {
    // Cropped at the left exactly for the stumps with left extent > low, a prefix of
    // by_left; past it only a right crop remains, impossible while high < W - right.
    // (Both loops are written out: the one an invocation does not take ends at once.)
    if (high < p.width - p.right) {
      for (uint s = 0u; s < p.stump_count; ++s) {
        const Stump st = by_left[s];
        if (max(0, -st.x0) <= low) break;
        total += left_cropped_test(st, low, high, d >= 0, py, row);
      }
    } else {
      for (uint s = 0u; s < p.stump_count; ++s) total += cropped_test(by_left[s], x, x2, py, row);
    }
  } else {
    // low >= left: never cropped at the left; at the right exactly for the stumps with
    // right extent > W - 1 - high, a prefix of by_right, where the common window is
    // [x0, W - high).
    for (uint s = 0u; s < p.stump_count; ++s) {
      const Stump st = by_right[s];
      if (max(0, st.x1 - 1) <= p.width - 1 - high) break;
      total += window_test(st, x, x2, BoxRect(st.x0, max(st.y0, -py), p.width - high, min(st.y1, p.height - py)), row);
    }
  }
  if (total != 0) acc[(uint(row) * uint(p.width) + uint(x)) * uint(p.candidate_count) + uint(c)] += total;
}
