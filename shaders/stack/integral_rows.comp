#version 450
// Integral images, pass 2 of 2: inclusive prefix sum along every row 1..grid_height of
// every plane, in place, over columns 1..grid_width (column 0 is the zero border).
// Reference: kernels_ref/integral.cpp.
//
// One invocation per (row, channel), scanning its row sequentially. This was measured
// against a workgroup-cooperative shared-memory scan (128 invocations, Hillis-Steele,
// barriers per step): on lavapipe the cooperative scan was ~9x slower, since every
// barrier is a full context switch of the workgroup there. Rows are independent and
// there are rows x channels of them, so the device stays busy. No subgroup operations,
// so nothing depends on the subgroup size; uint32 wraparound addition is associative,
// so the result is bit-identical to the reference.

layout(local_size_x = 64) in;

layout(std430, binding = 0) buffer Integral { uint sums[]; };  // [channel][gy][gx]

layout(push_constant) uniform Push {
  int grid_width;
  int grid_height;
} p;

void main() {
  const uint gy = gl_GlobalInvocationID.x + 1u;
  if (gy > uint(p.grid_height)) return;
  const uint channel = gl_WorkGroupID.y;
  const uint stride = uint(p.grid_width + 1);
  const uint row = channel * stride * uint(p.grid_height + 1) + gy * stride;

  uint running = 0u;
  for (uint x = 1u; x < stride; ++x) {
    running += sums[row + x];
    sums[row + x] = running;
  }
}
