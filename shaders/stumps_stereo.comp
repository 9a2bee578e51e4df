#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Second pass of the stereo stump evaluation: from the box-sum tables of
// stump_tables.comp, adds sum h(x, x - d) over a block of stumps of one representation to
// the int32 accumulator of every position of a band of rows and every disparity d, for
// every test whose rectangle is uncropped at both positions; stumps_stereo_border.comp
// then adds the cropped ones (the tables do not hold the common window there).
// Reference: kernels_ref/stumps.cpp; the rule for one stump is include/stump.inc, whose
// float test this repeats on the tables' sums.
// All three passes run at cell 1: on pixels, or for a bag of words on its grid of cells
// (kernels_ref/cell_candidates.hpp), so a position is its own grid column. (A per-lane
// division by a cell size would be scalarised on CPU drivers: lavapipe spent most of
// this shader's time in such divisions.)
//
// Each invocation owns PIXELS consecutive positions x CANDIDATES consecutive disparities
// of one row, kept in registers while the stumps stream past: per stump it reads PIXELS +
// PIXELS + CANDIDATES - 1 table entries for PIXELS x CANDIDATES tests (lavapipe gathers
// each load across the invocations, so loads per test set much of its speed). Those
// loops are unrolled so the accumulators stay registers (an indexed private array
// would live in memory). The host keeps a block within the driver's loop budget.

layout(local_size_x = 8) in;
layout(constant_id = 0) const int PIXELS = 8;
layout(constant_id = 1) const int CANDIDATES = 16;
layout(constant_id = 2) const int BLOCK = 1;  // stumps the uniform buffer holds

#include "stump_struct.inc"

// The read-only inputs are a uniform buffer for the stumps, which every invocation reads
// at the same index, and a texel buffer for the tables: lavapipe loads a uniform buffer
// at a uniform index once and gathers texel fetches across the invocations of a SIMD
// batch, where it turns every storage-buffer load into a branchy loop over them.
layout(std140, binding = 0) uniform Stumps { Stump stumps[BLOCK]; };
layout(binding = 1) uniform samplerBuffer tables;  // see stump_tables.comp
layout(std430, binding = 2) buffer Accumulator { int acc[]; };  // [row - row_begin][x][candidate]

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
  }

  [[unroll]] for (int i = 0; i < PIXELS; ++i)
    [[unroll]] for (int j = 0; j < CANDIDATES; ++j) {
      const int x = tile_x + i, c = first_c + j, x2 = x - d_first - j;
      if (x >= p.width || c >= p.candidate_count || x2 < 0 || x2 >= p.width) continue;
      const uint at = (uint(row) * uint(p.width) + uint(x)) * uint(p.candidate_count) + uint(c);
      acc[at] += total[i][j] + p.sum_b;
    }
}
