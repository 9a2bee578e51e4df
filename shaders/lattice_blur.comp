#version 450
// Permutohedral lattice, blur along one lattice direction: [1 2 1] / 4 with the two
// neighbours along it (absent neighbours count as 0), out of place. Same arithmetic as
// kernels_ref/permutohedral.cpp (`precise`: no fused multiply-adds). One invocation per
// (lattice point, channel), channel-fastest (contiguous reads); the host dispatches the d+1 directions in turn, ping-pong.

// Invocations are numbered row by row over a 2-D grid of workgroups (x, then y), so that
// more than maxComputeWorkGroupCount[0] x 64 of them can run in one dispatch.
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Neighbours { ivec2 neighbours[]; };  // [lattice point][direction]: (up, down), -1 absent
layout(std430, binding = 1) readonly buffer In { float lattice_in[]; };          // [lattice point][count]
layout(std430, binding = 2) writeonly buffer Out { float lattice_out[]; };

layout(push_constant) uniform Push {
  uint lattice_points;
  uint count;
  uint directions;  // d + 1
  uint direction;
} p;

void main() {
  const uint at = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (at >= p.lattice_points * p.count) return;
  const uint m = at / p.count, c = at % p.count;
  const ivec2 n = neighbours[m * p.directions + p.direction];
  const float a = n.x >= 0 ? lattice_in[uint(n.x) * p.count + c] : 0.0;
  const float b = n.y >= 0 ? lattice_in[uint(n.y) * p.count + c] : 0.0;
  precise float blurred = 0.5 * lattice_in[at] + 0.25 * (a + b);
  lattice_out[at] = blurred;
}
