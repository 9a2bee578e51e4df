#version 450
#extension GL_GOOGLE_include_directive : require
// Box-sum queries against integral-image planes: for each query (a rectangle relative
// to a pixel, a channel) the clipped box's sum and area, through the helper shared with
// the C++ reference (include/box_sum.inc). Reference: kernels_ref/box_sums.cpp.

#define MB_FUNC
#include "box_sum.inc"

layout(local_size_x = 64) in;

struct Query {
  int px;
  int py;
  int x0;
  int y0;
  int x1;
  int y1;
  uint channel;  // relative to the first plane of the bound integral range
  uint pad;
};

layout(std430, binding = 0) readonly buffer Integral { uint sums[]; };
layout(std430, binding = 1) readonly buffer Queries { Query queries[]; };
layout(std430, binding = 2) writeonly buffer Results { ivec2 results[]; };  // (sum, area)

layout(push_constant) uniform Push {
  int grid_width;
  int grid_height;
  uint query_count;
} p;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= p.query_count) return;
  const Query q = queries[i];
  const Box b = box_at(q.px, q.py, BoxRect(q.x0, q.y0, q.x1, q.y1), p.grid_width, p.grid_height);
  const uint base = q.channel * uint(p.grid_width + 1) * uint(p.grid_height + 1);
  results[i] = ivec2(MB_BOX_SUM(sums, base, p.grid_width, b), box_area(b));
}
