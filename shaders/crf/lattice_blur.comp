#version 450
#extension GL_GOOGLE_include_directive : require
// Permutohedral lattice, blur along one lattice direction: [1 2 1] / 4 with the two
// neighbours along it (absent neighbours count as 0), out of place. Same arithmetic as
// kernels_ref/permutohedral.cpp (`precise`: no fused multiply-adds). One invocation per
// (lattice point, channel), channel-fastest (contiguous reads); the host dispatches the d+1 directions in turn, ping-pong.

// Invocations are numbered row by row over a 2-D grid of workgroups (x, then y), so that
// more than maxComputeWorkGroupCount[0] x 64 of them can run in one dispatch.
layout(local_size_x = 64) in;
#include "division.inc"

// Read-only inputs as texel buffers (see lattice_splat.comp).
layout(binding = 0) uniform isamplerBuffer neighbours;  // [lattice point][direction]: (up, down), -1 absent
layout(binding = 1) uniform samplerBuffer lattice_in;   // [lattice point][count]
layout(std430, binding = 2) writeonly buffer Out { float lattice_out[]; };

layout(push_constant) uniform Push {
  uint lattice_points;
  uint count;
  uint directions;  // d + 1
  uint direction;
  uint count_magic;  // dividing by count (division.inc)
  uint count_shift;
} p;

void main() {
  const uint at = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (at >= p.lattice_points * p.count) return;
  const uint m = divide(at, p.count, p.count_magic, p.count_shift), c = at - m * p.count;
  const ivec2 n = texelFetch(neighbours, int(m * p.directions + p.direction)).xy;
  const float a = n.x >= 0 ? texelFetch(lattice_in, int(uint(n.x) * p.count + c)).r : 0.0;
  const float b = n.y >= 0 ? texelFetch(lattice_in, int(uint(n.y) * p.count + c)).r : 0.0;
  precise float blurred = 0.5 * texelFetch(lattice_in, int(at)).r + 0.25 * (a + b);
  lattice_out[at] = blurred;
}
