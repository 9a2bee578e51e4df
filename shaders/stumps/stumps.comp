#version 450
#extension GL_GOOGLE_include_directive : require
// The boosted classifier over pixel-candidate pairs: adds, for a group of stumps of one
// representation, sum h(x1, x1 + offset) to an int32 accumulator for every pixel of a
// band of rows and every candidate offset. Reference: kernels_ref/stumps.cpp; the rule
// for one stump is include/stump.inc, shared with it.
//
// One invocation per (pixel, candidate); it walks the group's stumps (the host keeps a
// group within the loop-iteration budget of the device). Integer accumulation makes the
// result independent of how stumps are grouped into dispatches.

#define MB_FUNC
#include "box_sum.inc"
#include "stump.inc"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int BLOCK = 1;  // stumps the uniform buffer holds

#include "stump_struct.inc"

// The integral images as texel buffers and the stumps, which every invocation reads at
// the same index, as a uniform buffer: lavapipe gathers texel fetches and loads a
// uniform-buffer member lane by lane in straight code, where it turns every
// storage-buffer load into a branchy loop over the invocations (see stumps_stereo.comp).
layout(binding = 0) uniform usamplerBuffer sums1;
layout(binding = 1) uniform usamplerBuffer sums2;
layout(std140, binding = 2) uniform Stumps { Stump stumps[BLOCK]; };
#define SUMS1(i) texelFetch(sums1, int(i)).r
#define SUMS2(i) texelFetch(sums2, int(i)).r
layout(std430, binding = 3) readonly buffer Candidates { ivec2 candidates[]; };
layout(std430, binding = 4) buffer Accumulator { int acc[]; };  // [row - row_begin][x][candidate]

layout(push_constant) uniform Push {
  int width;
  int height;
  int grid_width;
  int grid_height;
  int cell;
  uint stump_count;
  uint candidate_count;
  int row_begin;
} p;

void main() {
  const uint item = gl_GlobalInvocationID.x;  // x * candidate_count + candidate
  if (item >= uint(p.width) * p.candidate_count) return;
  const int x = int(item / p.candidate_count);
  const uint c = item % p.candidate_count;
  const int y = p.row_begin + int(gl_GlobalInvocationID.y);
  const ivec2 offset = candidates[c];
  const int x2 = x + offset.x, y2 = y + offset.y;
  if (x2 < 0 || y2 < 0 || x2 >= p.width || y2 >= p.height) return;

  const int p1x = x / p.cell, p1y = y / p.cell, p2x = x2 / p.cell, p2y = y2 / p.cell;
  const uint plane = uint(p.grid_width + 1) * uint(p.grid_height + 1);
  int total = 0;
  for (uint i = 0u; i < p.stump_count; ++i) {
    const Stump s = stumps[i];
    const BoxRect w = common_window(p1x, p1y, p2x, p2y, BoxRect(s.x0, s.y0, s.x1, s.y1), p.grid_width, p.grid_height);
    if (window_is_empty(w)) {
      total += s.b;
      continue;
    }
    const Box b1 = box_at(p1x, p1y, w, p.grid_width, p.grid_height);
    const Box b2 = box_at(p2x, p2y, w, p.grid_width, p.grid_height);
    const uint base = s.channel * plane;
    const int sum1 = MB_BOX_SUM_BY(SUMS1, base, p.grid_width, b1);
    const int sum2 = MB_BOX_SUM_BY(SUMS2, base, p.grid_width, b2);
    total += stump_value(sum1, sum2, box_area(b1), s.threshold, s.absolute != 0u, s.a, s.b);
  }
  const uint at = uint(gl_GlobalInvocationID.y) * uint(p.width) * p.candidate_count + item;
  acc[at] += total;
}
