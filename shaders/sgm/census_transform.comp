#version 450
// The census transform of kernels_ref/census.cpp: per pixel, one bit per pixel q of the
// window around it (the centre left out), set when I(q) < I(centre), pixels beyond the
// border taking the nearest border pixel's value; bits in row-major window order, the
// first window pixel in the lowest bit of the 64-bit result (stored as two uints, low
// word first).

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Grey { uint grey[]; };     // [y * W + x] bytes, four to a uint
layout(std430, binding = 1) writeonly buffer Census { uvec2 census[]; };  // [y * W + x]

layout(push_constant) uniform Push {
  int width, height;
  int window_width, window_height;
} p;

uint intensity(int x, int y) {
  const uint i = uint(clamp(y, 0, p.height - 1) * p.width + clamp(x, 0, p.width - 1));
  return (grey[i >> 2] >> (8u * (i & 3u))) & 0xFFu;
}

void main() {  // x along the workgroups' axis 0, y along axis 1
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width) return;
  const int i = y * p.width + x;
  const uint centre = intensity(x, y);
  const int rx = p.window_width / 2, ry = p.window_height / 2;
  uvec2 bits = uvec2(0u);
  uint bit = 0u;
  for (int dy = -ry; dy <= ry; ++dy)
    for (int dx = -rx; dx <= rx; ++dx) {
      if (dx == 0 && dy == 0) continue;
      if (intensity(x + dx, y + dy) < centre) {
        if (bit < 32u) bits.x |= 1u << bit;
        else bits.y |= 1u << (bit - 32u);
      }
      ++bit;
    }
  census[i] = bits;
}
