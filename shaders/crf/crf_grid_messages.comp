#version 450
#extension GL_GOOGLE_include_directive : require
// Mean-field messages of the CRF on a label grid (flow; no planes): per pixel
// M(l) = Σ_l' a(l') w(|Δcolumn|) w(|Δrow|) over the sources l' within MB_CRF_TRUNCATION
// standard deviations of target l in both grid axes, w(k) = exp(-k²/2σ²). The box and
// the product weight are separable, so the host runs this twice (the reference's
// grid_messages in kernels_ref/mean_field.cpp, in float where it uses double):
//   axis 0: t(row, column) = Σ_c a(row, c) w(|c - column|), sources of negligible mass
//           skipped;
//   axis 1: M(row, column) = Σ_r t(r, column) w(|r - row|).
//
// One invocation per (pixel of the bound chunk, range of target labels): a range keeps
// the loop iterations within the device's loop budget (the host picks it).

#include "crf_messages.inc"

layout(local_size_x = 64) in;

layout(binding = 0) uniform samplerBuffer source;  // [pixel - first][labels]: a, or t
layout(std430, binding = 1) writeonly buffer Target { float target[]; };  // [pixel - first][labels]: t, or M

layout(push_constant) uniform Push {
  uint pixels;        // in this chunk
  int labels;
  int target_range;   // target labels per invocation
  int label_columns;  // the labels form a row-major grid this wide
  float sigma2;       // σ_pln² in grid steps²
  uint axis;          // 0: along each grid row, 1: along each grid column
} p;

void main() {
  const uint k = gl_GlobalInvocationID.x;
  if (k >= p.pixels) return;
  const int t0 = int(gl_GlobalInvocationID.y) * p.target_range;
  const int t1 = min(p.labels, t0 + p.target_range);
  const int columns = p.label_columns, rows = p.labels / p.label_columns;
  const int reach = int(floor(float(MB_CRF_TRUNCATION) * sqrt(p.sigma2)));
  const int at = int(k) * p.labels;
  for (int l = t0; l < t1; ++l) {
    const int row = l / columns, column = l % columns;
    float sum = 0.0;
    if (p.axis == 0u) {
      for (int c = max(0, column - reach); c <= min(columns - 1, column + reach); ++c) {
        const float a = texelFetch(source, at + row * columns + c).r;
        if (a > MB_CRF_NEGLIGIBLE_MASS) sum += a * exp(-float((c - column) * (c - column)) / (2.0 * p.sigma2));
      }
    } else {
      for (int r = max(0, row - reach); r <= min(rows - 1, row + reach); ++r)
        sum += texelFetch(source, at + r * columns + column).r * exp(-float((r - row) * (r - row)) / (2.0 * p.sigma2));
    }
    target[at + l] = sum;
  }
}
