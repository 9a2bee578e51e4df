#version 450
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

layout(std430, binding = 0) readonly buffer Vertices { int vertices[]; };      // [point][d+1] lattice point indices
layout(std430, binding = 1) readonly buffer Weights { float weights[]; };      // [point][d+1]
layout(std430, binding = 2) readonly buffer Lattice { float lattice[]; };      // [lattice point][count]
layout(std430, binding = 3) readonly buffer Normaliser { float normaliser[]; };  // [point]
layout(std430, binding = 4) writeonly buffer Out { float out_values[]; };      // [point - first_point][out_stride]

layout(push_constant) uniform Push {
  uint first_point;
  uint points;      // in this chunk
  uint count;       // channels of the block
  uint out_stride;
  uint out_offset;  // where the block's channels start within a point's outputs
  uint vertices_per_point;
} p;

void main() {
  const uint at = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (at >= p.points * p.count) return;
  const uint k = at / p.count, c = at % p.count;
  const uint point = p.first_point + k;
  precise float sum = 0.0;
  for (uint r = 0u; r < p.vertices_per_point; ++r) {
    const uint slot = point * p.vertices_per_point + r;
    sum += weights[slot] * lattice[uint(vertices[slot]) * p.count + c];
  }
  precise float mean = sum / normaliser[point];
  out_values[k * p.out_stride + p.out_offset + c] = mean;
}
