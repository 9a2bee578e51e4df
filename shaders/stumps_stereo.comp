#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Second pass of the stereo stump evaluation: from the box-sum tables of
// stump_tables.comp, adds sum h(x, x - d) over a block of stumps of one representation to
// the int32 accumulator of every position of a band of rows and every disparity d.
// Reference: kernels_ref/stumps.cpp; the rule for one stump is include/stump.inc.
// Both passes run at cell 1: on pixels, or for a bag of words on its grid of cells
// (kernels_ref/cell_candidates.hpp), so a position is its own grid column. (A per-lane
// division by a cell size would be scalarised on CPU drivers: lavapipe spent most of
// this shader's time in such divisions.)
//
// Each invocation owns PIXELS consecutive pixels x CANDIDATES consecutive disparities of
// one row, kept in registers while the stumps stream past: per stump it reads PIXELS +
// PIXELS + CANDIDATES - 1 table entries for PIXELS x CANDIDATES tests (lavapipe turns
// every per-invocation buffer load into a scalar loop, so loads per test set its
// speed). Those loops are unrolled so the accumulators stay registers (an indexed
// private array would live in memory). Where the stump's rectangle is cropped at a
// pixel or at one of its x2 (the tables do not hold the common window there), or x2
// leaves the image, the invocation walks its candidates one by one in a loop that is
// not unrolled, evaluates cropped ones from the integral images exactly as the
// reference does, and adds to its own entries of the accumulator buffer directly. The
// host keeps a block within the driver's loop budget.

#define MB_FUNC
#include "box_sum.inc"
#include "stump.inc"

layout(local_size_x = 8) in;
layout(constant_id = 0) const int PIXELS = 8;
layout(constant_id = 1) const int CANDIDATES = 16;
layout(constant_id = 2) const int BLOCK = 1;  // stumps the uniform buffer holds

#include "stump_struct.inc"

// The read-only inputs are texel buffers and, for the stumps, which every invocation
// reads at the same index, a uniform buffer: lavapipe gathers texel fetches across the
// invocations of a SIMD batch and loads a uniform buffer at a uniform index once, where
// it turns every storage-buffer load into a branchy loop over the invocations.
layout(binding = 0) uniform usamplerBuffer sums1;
layout(binding = 1) uniform usamplerBuffer sums2;
layout(std140, binding = 2) uniform Stumps { Stump stumps[BLOCK]; };
layout(binding = 3) uniform samplerBuffer tables;  // see stump_tables.comp
#define SUMS1(i) texelFetch(sums1, int(i)).r
#define SUMS2(i) texelFetch(sums2, int(i)).r
layout(std430, binding = 4) buffer Accumulator { int acc[]; };           // [row - row_begin][x][candidate]

layout(push_constant) uniform Push {
  int width;   // of the grid the stumps run on (= its pixels)
  int height;
  uint stump_count;
  int d_min;
  int candidate_count;
  int row_begin;
  int rows;
  int sum_b;  // sum of the block's b, which every candidate inside the image gets
} p;

void main() {
  const int tile_x = int(gl_GlobalInvocationID.x) * PIXELS;
  if (tile_x >= p.width) return;
  const int first_c = int(gl_GlobalInvocationID.y) * CANDIDATES;
  const int row = int(gl_GlobalInvocationID.z);
  const int py = p.row_begin + row;
  const int d_first = p.d_min + first_c;          // disparity of candidate j is d_first + j
  const int x2_lo = tile_x - d_first - (CANDIDATES - 1);  // x2 of pixel i, candidate j: x2_lo + i - j + CANDIDATES - 1
  const uint plane = uint(p.width + 1) * uint(p.height + 1);

  int total[PIXELS][CANDIDATES];
  [[unroll]] for (int i = 0; i < PIXELS; ++i)
    [[unroll]] for (int j = 0; j < CANDIDATES; ++j) total[i][j] = 0;

  for (uint s = 0u; s < p.stump_count; ++s) {
    const Stump st = stumps[s];
    const int y0 = max(st.y0, -py), y1 = min(st.y1, p.height - py);
    if (y0 >= y1 || st.x0 >= st.x1) continue;  // empty common window in this row: b only
    precise const float threshold = st.threshold * float((st.x1 - st.x0) * (y1 - y0));
    const uint row1 = (s * uint(p.rows) + uint(row)) * 2u * uint(p.width), row2 = row1 + uint(p.width);
    // Positions where the rectangle is uncropped: [first, last].
    const int first = max(0, -st.x0), last = min(p.width - 1, p.width - st.x1);
    // The test from the tables for every candidate whose rectangle is uncropped at x and
    // at x2 (both in [first, last], which lies inside the image); loads are clamped into
    // the row and their values unused elsewhere.
    float f1[PIXELS];
    float f2[PIXELS + CANDIDATES - 1];
    bool uncropped1[PIXELS];
    bool uncropped2[PIXELS + CANDIDATES - 1];
    [[unroll]] for (int i = 0; i < PIXELS; ++i) {
      const int x = tile_x + i;
      uncropped1[i] = x >= first && x <= last;
      f1[i] = texelFetch(tables, int(row1) + clamp(x, 0, p.width - 1)).r;
    }
    [[unroll]] for (int m = 0; m < PIXELS + CANDIDATES - 1; ++m) {
      const int x2 = x2_lo + m;
      uncropped2[m] = x2 >= first && x2 <= last;
      f2[m] = texelFetch(tables, int(row2) + clamp(x2, 0, p.width - 1)).r;
    }
    [[unroll]] for (int i = 0; i < PIXELS; ++i)
      [[unroll]] for (int j = 0; j < CANDIDATES; ++j) {
        precise const float signed_difference = f1[i] - f2[i - j + CANDIDATES - 1];
        const float difference = st.absolute != 0u ? abs(signed_difference) : signed_difference;
        total[i][j] += uncropped1[i] && uncropped2[i - j + CANDIDATES - 1] && difference > threshold ? st.a : 0;
      }
    if (tile_x >= first && tile_x + PIXELS - 1 <= last && x2_lo >= first && x2_lo + PIXELS + CANDIDATES - 2 <= last)
      continue;  // nothing cropped in this tile

    // The cropped candidates inside the image, by the reference's rule. For pixel i they
    // are all candidates when x is cropped, else those with x2 right of `last` (j below
    // j_right) or left of `first` (j above j_left).
    for (int i = 0; i < PIXELS; ++i) {
      const int x = tile_x + i;
      if (x >= p.width) break;
      const int j_lo = max(0, x - d_first - (p.width - 1)), j_hi = min(min(CANDIDATES, p.candidate_count - first_c), x - d_first + 1);
      const bool x_cropped = x < first || x > last;
      const int j_right = x_cropped ? j_hi : min(j_hi, x - d_first - last);  // x2 > last for j < j_right
      const int j_left = x_cropped ? j_hi : max(j_right, x - d_first - first + 1);  // x2 < first for j >= j_left
      for (int j = j_lo; j < j_hi; ++j) {
        if (j >= j_right && j < j_left) j = j_left;  // skip the uncropped run
        if (j >= j_hi) break;
        const int x2 = x - d_first - j;
        const BoxRect w = common_window(x, py, x2, py, BoxRect(st.x0, st.y0, st.x1, st.y1), p.width, p.height);
        if (window_is_empty(w)) continue;
        const Box b1 = box_at(x, py, w, p.width, p.height);
        const Box b2 = box_at(x2, py, w, p.width, p.height);
        const uint base = st.channel * plane;
        acc[(uint(row) * uint(p.width) + uint(x)) * uint(p.candidate_count) + uint(first_c + j)] +=
            stump_value(MB_BOX_SUM_BY(SUMS1, base, p.width, b1), MB_BOX_SUM_BY(SUMS2, base, p.width, b2),
                        box_area(b1), st.threshold, st.absolute != 0u, st.a, 0);
      }
    }
  }

  [[unroll]] for (int i = 0; i < PIXELS; ++i)
    [[unroll]] for (int j = 0; j < CANDIDATES; ++j) {
      const int x = tile_x + i, c = first_c + j, x2 = x - d_first - j;
      if (x >= p.width || c >= p.candidate_count || x2 < 0 || x2 >= p.width) continue;
      const uint at = (uint(row) * uint(p.width) + uint(x)) * uint(p.candidate_count) + uint(c);
      acc[at] += total[i][j] + p.sum_b;
    }
}
