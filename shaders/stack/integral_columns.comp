#version 450
// Integral images, pass 1 of 2: accumulates each channel into CELL x CELL cells and
// takes the running sum down each cell column, writing rows 1..grid_height of the
// integral planes (row 0 and column 0, the zero border, are written here too).
// Pass 2 (integral_rows.comp) then scans each row. Reference: kernels_ref/integral.cpp.
//
// One invocation per (cell column, channel): adjacent invocations read adjacent
// columns, so the loads of every row are contiguous. All sums are uint32 with
// wraparound (see include/box_sum.inc for why this keeps box sums exact).

layout(local_size_x = 64) in;
layout(constant_id = 0) const int CELL = 1;  // 1: full resolution; k: a k x k grid

layout(std430, binding = 0) readonly buffer Values { int values[]; };   // [channel][y][x]
layout(std430, binding = 1) writeonly buffer Integral { uint sums[]; }; // [channel][gy][gx]

layout(push_constant) uniform Push {
  int image_width;
  int image_height;
  int grid_width;
  int grid_height;
} p;

void main() {
  const int gx = int(gl_GlobalInvocationID.x);
  const uint channel = gl_WorkGroupID.y;
  if (gx >= p.grid_width) return;

  const uint stride = uint(p.grid_width + 1);
  const uint out_base = channel * stride * uint(p.grid_height + 1);
  const uint in_base = channel * uint(p.image_width) * uint(p.image_height);
  const int x0 = gx * CELL;
  const int x1 = min(x0 + CELL, p.image_width);

  sums[out_base + uint(gx + 1)] = 0u;                           // zero border row
  if (gx == 0) {
    for (int gy = 0; gy <= p.grid_height; ++gy) sums[out_base + uint(gy) * stride] = 0u;  // zero border column
  }

  uint running = 0u;
  for (int gy = 0; gy < p.grid_height; ++gy) {
    const int y0 = gy * CELL;
    const int y1 = min(y0 + CELL, p.image_height);
    for (int y = y0; y < y1; ++y) {
      const uint row = in_base + uint(y) * uint(p.image_width);
      for (int x = x0; x < x1; ++x) running += uint(values[row + uint(x)]);
    }
    sums[out_base + uint(gy + 1) * stride + uint(gx + 1)] = running;
  }
}
