#version 450
// The census matching cost of kernels_ref/census.cpp over one band of rows: the Hamming
// distance of left census (x, y) and right census (x - d, y), d = d_min + k, or 255
// (kCensusOutside) where x - d leaves the image. One invocation per four consecutive
// bytes of the [pixel][k] volume, packed into one uint as a little-endian host stores them.

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Left { uvec2 left[]; };    // [y * W + x]
layout(std430, binding = 1) readonly buffer Right { uvec2 right[]; };
layout(std430, binding = 2) writeonly buffer Cost { uint cost[]; };    // bytes [(y - y_begin) * W + x][D], four to a uint

layout(push_constant) uniform Push {
  int width;
  int y_begin, y_end;
  int d_min, disparities;
} p;

void main() {
  // Workgroups in rows of gl_NumWorkGroups.x (a band may need more than one axis allows).
  const uint word = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  const uint elements = uint((p.y_end - p.y_begin) * p.width * p.disparities);
  if (word * 4u >= elements) return;
  uint packed = 0u;
  for (uint b = 0u; b < 4u; ++b) {
    const uint element = word * 4u + b;
    if (element >= elements) break;
    const int pixel = int(element / uint(p.disparities)), k = int(element % uint(p.disparities));
    const int x = pixel % p.width, row = p.y_begin + pixel / p.width;
    const int xr = x - (p.d_min + k);
    uint c = 255u;
    if (xr >= 0 && xr < p.width) {
      const uvec2 a = left[row * p.width + x], r = right[row * p.width + xr];
      c = uint(bitCount(a.x ^ r.x) + bitCount(a.y ^ r.y));
    }
    packed |= c << (8u * b);
  }
  cost[word] = packed;
}
