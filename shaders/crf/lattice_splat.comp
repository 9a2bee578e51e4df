#version 450
#extension GL_GOOGLE_include_directive : require
// Permutohedral lattice, splat: every lattice point gathers the barycentric-weighted
// values of the points in its simplices, in increasing point order, from a contribution
// list sorted on the host (PermutohedralLattice::splat_entries). No atomics: the sum of
// each lattice point is one invocation's fixed-order loop, so the result is the same
// bits every run, and the same bits as kernels_ref/permutohedral.cpp (same order, no
// contraction into fused multiply-adds: `precise`).
//
// One invocation per (lattice point, channel of the block), numbered channel-fastest so
// that neighbouring invocations run the same loop over the same entries and read
// neighbouring values (SIMD lanes on lavapipe, a warp on a GPU). Work is split into passes
// (host/crf/device_lattice.cpp): each pass covers the entries whose points lie in one
// bound chunk of the values and at most a loop budget of them per lattice point, and adds
// to what the previous passes left (`accumulate`), which keeps the reference's order.
//
// The value of channel c at point j is factor(j) * values[j][channel_offset + c], where
// factor is 1 or a moment of j's pixel position (x, y, x², xy, y² about the image
// centre) for the CRF's planar messages (kernels_ref/mean_field.hpp).

// Invocations are numbered row by row over a 2-D grid of workgroups (x, then y), so that
// more than maxComputeWorkGroupCount[0] x 64 of them can run in one dispatch.
layout(local_size_x = 64) in;
#include "division.inc"
// d + 1, fixed per lattice: the entry's point is a division by a constant (multiply and
// shift) instead of a per-lane integer division, which lavapipe runs lane by lane.
layout(constant_id = 0) const int VERTICES = 1;

// Read-only inputs as texel buffers (lavapipe gathers texel fetches across invocations,
// where it loads from a storage buffer in a branchy loop over them).
layout(binding = 0) uniform isamplerBuffer ranges;  // per lattice point: entries [x, y) of this pass
layout(binding = 1) uniform isamplerBuffer entries;  // point * (d+1) + vertex slot, sorted
layout(binding = 2) uniform samplerBuffer weights;   // barycentric weight per (point, slot)
layout(binding = 3) uniform samplerBuffer values;    // [point - first_point][stride]
layout(std430, binding = 4) buffer Lattice { float lattice[]; };            // [lattice point][count]

layout(push_constant) uniform Push {
  uint lattice_points;
  uint count;           // channels of the block
  uint stride;          // floats per point in Values
  uint channel_offset;  // first channel of the block within a point's values
  int first_point;      // point of Values[0]
  int moment;           // 0: 1, 1: x, 2: y, 3: x², 4: xy, 5: y²
  int width;            // image width and height, for the moments
  int height;
  uint accumulate;      // 0: first pass (start from 0), else add to the lattice
  uint count_magic;     // dividing by count and by width (division.inc)
  uint count_shift;
  uint width_magic;
  uint width_shift;
} p;

float moment_factor(int point) {
  // A loop rather than an if, so that the divisions cost nothing where no moment is
  // wanted: lavapipe runs both sides of a branch, but a loop only while an invocation
  // takes it (p.moment is the same in all).
  precise float f = 1.0;
  for (int once = p.moment != 0 ? 0 : 1; once < 1; ++once) {
    // Exact in float for any image below 2^23 pixels a side, as the reference's double.
    const int row = int(divide(uint(point), uint(p.width), p.width_magic, p.width_shift));
    const float x = float(point - row * p.width) - 0.5 * float(p.width - 1);
    const float y = float(row) - 0.5 * float(p.height - 1);
    switch (p.moment) {
      case 1: f = x; break;
      case 2: f = y; break;
      case 3: f = x * x; break;
      case 4: f = x * y; break;
      default: f = y * y; break;
    }
  }
  return f;
}

void main() {
  const uint at = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (at >= p.lattice_points * p.count) return;
  const uint m = divide(at, p.count, p.count_magic, p.count_shift), c = at - m * p.count;
  precise float sum = p.accumulate != 0u ? lattice[at] : 0.0;
  const ivec2 range = texelFetch(ranges, int(m)).xy;
  for (int e = range.x; e < range.y; ++e) {
    const int entry = texelFetch(entries, e).r;
    const int point = entry / VERTICES;
    precise float value = moment_factor(point) * texelFetch(values, int(uint(point - p.first_point) * p.stride + p.channel_offset + c)).r;
    sum += texelFetch(weights, entry).r * value;
  }
  lattice[at] = sum;
}
