#version 450
#extension GL_GOOGLE_include_directive : require
// First pass of the stereo stump evaluation (second: stumps_stereo.comp): for a block of
// stumps of one representation and a band of rows, the box sums of each stump's
// rectangle at every pixel of both images, as floats. The rectangle is cropped to the
// rows of the common window (for stereo both positions share the row, so those rows
// are the same at x1 and x2). Where a column of it falls outside the grid the entry is
// 0 and unused: the second pass knows those pixels from the rectangle and evaluates
// their candidates by the reference's rule (no NaN is relied on: devices need not keep it).
// Reference: kernels_ref/stumps.cpp (these are its box sums over the common window
// wherever the window is the y-cropped rectangle).

#define MB_FUNC
#include "box_sum.inc"

layout(local_size_x = 64) in;

#include "stump_struct.inc"

layout(std430, binding = 0) readonly buffer Integral1 { uint sums1[]; };
layout(std430, binding = 1) readonly buffer Integral2 { uint sums2[]; };
layout(std430, binding = 2) readonly buffer Stumps { Stump stumps[]; };
// [stump][row - row_begin][image][x]
layout(std430, binding = 3) writeonly buffer Tables { float tables[]; };

layout(push_constant) uniform Push {
  int width;
  int grid_width;
  int grid_height;
  int cell;
  int row_begin;
  int rows;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x);
  if (x >= p.width) return;
  const int row = int(gl_GlobalInvocationID.y);
  const uint s = gl_GlobalInvocationID.z;
  const Stump st = stumps[s];
  const int px = x / p.cell, py = (p.row_begin + row) / p.cell;
  const BoxRect r = BoxRect(st.x0, max(st.y0, -py), st.x1, min(st.y1, p.grid_height - py));
  const bool inside = r.y0 < r.y1 && r.x0 < r.x1 && px >= -r.x0 && px <= p.grid_width - r.x1;
  float f1 = 0.0, f2 = 0.0;
  if (inside) {
    const Box b = box_at(px, py, r, p.grid_width, p.grid_height);
    const uint base = st.channel * uint(p.grid_width + 1) * uint(p.grid_height + 1);
    f1 = float(MB_BOX_SUM(sums1, base, p.grid_width, b));
    f2 = float(MB_BOX_SUM(sums2, base, p.grid_width, b));
  }
  const uint at = ((s * uint(p.rows) + uint(row)) * 2u) * uint(p.width) + uint(x);
  tables[at] = f1;
  tables[at + uint(p.width)] = f2;
}
