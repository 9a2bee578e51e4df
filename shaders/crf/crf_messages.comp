#version 450
#extension GL_GOOGLE_include_directive : require
// Mean-field messages of the stereo CRF from the filtered marginals (and their position
// moments, with planarity): the moment-matched planar compatibility of
// kernels_ref/mean_field.hpp, evaluated in float where the reference uses double (the
// inputs, the filtered moments, are the same floats).
//
// For every source label l' of pixel i: its kernel-weighted mass a, and with planarity the
// mean shift m and variance v of p_i·(x_j - x_i) under it; the message to label l gets
// a sqrt(σ²/(σ²+v)) exp(-(l' - m - l)²/2(σ²+v)), for l within MB_CRF_TRUNCATION standard
// deviations, evaluated along l by the reference's recurrence.
// (A label grid, flow's, has its own messages: crf_grid_messages.comp.)
//
// One invocation per (pixel of the bound chunk, range of target labels): a range keeps
// the loop iterations within the device's loop budget (the host picks it).

#include "crf_messages.inc"

layout(local_size_x = 64) in;

// Read-only inputs as texel buffers (see lattice_splat.comp).
layout(binding = 0) uniform samplerBuffer filtered;  // [pixel - first][moments][labels]
layout(binding = 1) uniform samplerBuffer slopes;    // [pixel]: plane slope, labels per pixel
#define FILTERED(i) texelFetch(filtered, int(i)).r
// Not writeonly: the messages accumulate in place (read, add, write).
layout(std430, binding = 2) buffer Messages { float messages[]; };  // [pixel - first][labels]

layout(push_constant) uniform Push {
  uint first_pixel;
  uint pixels;        // in this chunk
  int labels;
  int target_range;   // target labels per invocation
  int width;
  int height;
  float sigma2;       // σ_pln²
  uint planar;        // 0: p = 0 (one moment per label), else six
} p;

void main() {
  const uint k = gl_GlobalInvocationID.x;
  if (k >= p.pixels) return;
  const int t0 = int(gl_GlobalInvocationID.y) * p.target_range;
  const int t1 = min(p.labels, t0 + p.target_range);
  if (t0 >= t1) return;
  const uint pixel = p.first_pixel + k;
  const uint labels = uint(p.labels);
  const uint f = k * labels * (p.planar != 0u ? 6u : 1u);
  const uint out_at = k * labels;
  for (int l = t0; l < t1; ++l) messages[out_at + uint(l)] = 0.0;

  const vec2 slope = p.planar != 0u ? texelFetch(slopes, int(pixel)).xy : vec2(0.0);
  const float xi = float(int(pixel) % p.width) - 0.5 * float(p.width - 1);
  const float yi = float(int(pixel) / p.width) - 0.5 * float(p.height - 1);
  for (int source = 0; source < p.labels; ++source) {
    const float a = FILTERED(f + uint(source));
    if (!(a > MB_CRF_NEGLIGIBLE_MASS)) continue;
    float shift = 0.0, variance = 0.0;
    if (p.planar != 0u) {
      const uint s = f + uint(source);
      const float ex = FILTERED(s + labels) / a, ey = FILTERED(s + 2u * labels) / a;
      const float vxx = FILTERED(s + 3u * labels) / a - ex * ex;
      const float vxy = FILTERED(s + 4u * labels) / a - ex * ey;
      const float vyy = FILTERED(s + 5u * labels) / a - ey * ey;
      shift = slope.x * (ex - xi) + slope.y * (ey - yi);
      variance = max(0.0, slope.x * slope.x * vxx + 2.0 * slope.x * slope.y * vxy + slope.y * slope.y * vyy);
    }
    const float s2 = p.sigma2 + variance, amplitude = a * sqrt(p.sigma2 / s2);
    const float centre = float(source) - shift, reach = float(MB_CRF_TRUNCATION) * sqrt(s2);
    const int lo = max(t0, int(ceil(centre - reach)));
    const int hi = min(t1 - 1, int(floor(centre + reach)));
    if (lo > hi) continue;
    const float t = float(lo) - centre;
    float g = amplitude * exp(-t * t / (2.0 * s2)), ratio = exp(-(2.0 * t + 1.0) / (2.0 * s2));
    const float step = exp(-1.0 / s2);
    for (int l = lo; l <= hi; ++l) {
      messages[out_at + uint(l)] += g;
      g *= ratio;
      ratio *= step;
    }
  }
}
