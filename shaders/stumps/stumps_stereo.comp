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
// WINDOW table entries, as vec4s, for PIXELS x CANDIDATES tests (lavapipe gathers each
// fetch across the invocations, so fetches per test set much of its speed, and a vec4
// costs about what one float does). Those loops are unrolled so the accumulators stay
// registers (an indexed private array would live in memory). The host keeps a block
// within the driver's loop budget.

layout(local_size_x = 8) in;
layout(constant_id = 0) const int PIXELS = 8;       // a multiple of 4
layout(constant_id = 1) const int CANDIDATES = 16;  // a multiple of 4
layout(constant_id = 2) const int BLOCK = 1;  // stumps the uniform buffer holds
const int WINDOW = PIXELS + CANDIDATES - 1;   // positions x2 of a tile
const int WINDOW_VEC4S = (WINDOW + 3) / 4;

#include "stump_struct.inc"

// The read-only inputs are a uniform buffer for the stumps, which every invocation reads
// at the same index, and a texel buffer for the tables: lavapipe gathers texel fetches
// across the invocations of a SIMD batch and loads a uniform-buffer member lane by lane
// in straight code (once only at a constant or push-constant index, which a loop counter
// is not), where it turns every storage-buffer load into a branchy loop over them.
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
  int shift;        // the tables' layout (stump_tables.comp): image 2's x2 sits at x2 + shift,
  int row1_floats;  // chosen so that every invocation's window of f2 starts a vec4
  int row2_floats;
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
    const int a = y0 >= y1 || st.x0 >= st.x1 ? 0 : st.a;  // an empty common window in this row: b only
    precise const float threshold = st.threshold * float((st.x1 - st.x0) * (y1 - y0));
    // The stump's two table rows, in vec4s.
    const int texels1 = int(((s * uint(p.rows) + uint(row)) * uint(p.row1_floats + p.row2_floats)) >> 2);
    const int texels2 = texels1 + (p.row1_floats >> 2);
    // Positions where the rectangle is uncropped: [first, last].
    const int first = max(0, -st.x0), last = min(p.width - 1, p.width - st.x1);
    // The test from the tables for every candidate whose rectangle is uncropped at x and
    // at x2 (both in [first, last], which lies inside the image). Per test the work is a
    // subtraction, an and (|difference| clears the sign bit, `magnitude`), the comparison,
    // two ands (a where x is uncropped, a mask where x2 is) and the addition: bit
    // operations in place of selects, since lavapipe runs those on every test of every
    // stump.
    const uint magnitude = st.absolute != 0u ? 0x7fffffffu : 0xffffffffu;
    // The tables are read four entries at a time (a quarter of the fetches): the tile's
    // x start a vec4 since PIXELS is a multiple of 4, and its window of x2 does through
    // the shift. Vec4s past either end of a row are clamped into it; they hold no entry
    // a test uses.
    vec4 near1[PIXELS / 4];
    [[unroll]] for (int k = 0; k < PIXELS / 4; ++k)
      near1[k] = texelFetch(tables, texels1 + min((tile_x >> 2) + k, (p.row1_floats >> 2) - 1));
    vec4 near2[WINDOW_VEC4S];
    const int window2 = (x2_lo + p.shift) >> 2;  // exact: x2_lo + shift is a multiple of 4
    [[unroll]] for (int k = 0; k < WINDOW_VEC4S; ++k)
      near2[k] = texelFetch(tables, texels2 + clamp(window2 + k, 0, (p.row2_floats >> 2) - 1));
    float f1[PIXELS];
    int a_at[PIXELS];  // a where the rectangle is uncropped at x, else 0
    float f2[WINDOW];
    int kept[WINDOW];  // all ones where it is uncropped at x2, else 0
    [[unroll]] for (int i = 0; i < PIXELS; ++i) {
      const int x = tile_x + i;
      a_at[i] = x >= first && x <= last ? a : 0;
      f1[i] = near1[i / 4][i % 4];
    }
    [[unroll]] for (int m = 0; m < WINDOW; ++m) {
      const int x2 = x2_lo + m;
      kept[m] = x2 >= first && x2 <= last ? -1 : 0;
      f2[m] = near2[m / 4][m % 4];
    }
    [[unroll]] for (int i = 0; i < PIXELS; ++i)
      [[unroll]] for (int j = 0; j < CANDIDATES; ++j) {
        const int m = i - j + CANDIDATES - 1;
        precise const float signed_difference = f1[i] - f2[m];
        const float difference = uintBitsToFloat(floatBitsToUint(signed_difference) & magnitude);
        total[i][j] += (difference > threshold ? a_at[i] : 0) & kept[m];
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
