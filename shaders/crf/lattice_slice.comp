#version 450
#extension GL_GOOGLE_include_directive : require
// Permutohedral lattice, slice and normalise: every point reads the barycentric
// combination of its simplex's d+1 vertices and divides it by the filtered constant 1
// (the normaliser, computed with the lattice on the host), i.e. the kernel-weighted mean
// of the values. Same order and operations as kernels_ref/permutohedral.cpp
// (filter_normalised); `precise` keeps products and sums unfused.
//
// One invocation per (point of the bound chunk, channel of the block), channel-fastest.

// Invocations are numbered row by row over a 2-D grid of workgroups (x, then y), so that
// more than maxComputeWorkGroupCount[0] x 64 of them can run in one dispatch.
layout(local_size_x = 64) in;
#include "division.inc"

// Read-only inputs as texel buffers (see lattice_splat.comp).
layout(binding = 0) uniform isamplerBuffer vertices;   // [point][d+1] lattice point indices
layout(binding = 1) uniform samplerBuffer weights;     // [point][d+1]
layout(binding = 2) uniform samplerBuffer lattice;     // [lattice point][count]
layout(binding = 3) uniform samplerBuffer normaliser;  // [point]
layout(std430, binding = 4) writeonly buffer Out { float out_values[]; };      // [point - first_point][out_stride]

layout(push_constant) uniform Push {
  uint first_point;
  uint points;      // in this chunk
  uint count;       // channels of the block
  uint out_stride;
  uint out_offset;  // where the block's channels start within a point's outputs
  uint vertices_per_point;
  uint count_magic;  // dividing by count (division.inc)
  uint count_shift;
} p;

void main() {
  const uint at = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (at >= p.points * p.count) return;
  const uint k = divide(at, p.count, p.count_magic, p.count_shift), c = at - k * p.count;
  const uint point = p.first_point + k;
  precise float sum = 0.0;
  for (uint r = 0u; r < p.vertices_per_point; ++r) {
    const uint slot = point * p.vertices_per_point + r;
    sum += texelFetch(weights, int(slot)).r * texelFetch(lattice, int(uint(texelFetch(vertices, int(slot)).r) * p.count + c)).r;
  }
  precise float mean = sum / texelFetch(normaliser, int(point)).r;
  out_values[k * p.out_stride + p.out_offset + c] = mean;
}
