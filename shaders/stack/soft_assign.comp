#version 450
#extension GL_EXT_control_flow_attributes : require
// Soft assignment of descriptors to visual words: per pixel the 8 nearest words of a
// codebook and their fixed-point kernel weights. Reference and the exact definition:
// kernels_ref/soft_assign.hpp (same ranking and tie rule, same weight formula).
//
// One invocation per pixel streams through all word centres, which every invocation
// reads in the same order (a broadcast on GPUs, cache-resident on lavapipe), keeping a
// sorted top-8 by insertion. Descriptors and centres are zero-padded to whole vec4s
// (zeros add nothing to a distance); squared differences are still accumulated one
// dimension at a time, in the reference's order.
//
// vec4 steps also keep the loop count low: llvmpipe ends any shader whose loops take
// more than 65535 iterations in total per invocation (LP_MAX_TGSI_LOOP_ITERATIONS),
// silently. The host checks words x (DIMS4 + 8) against that budget.

layout(local_size_x = 64) in;
layout(constant_id = 0) const int DIMS4 = 4;  // descriptor size in vec4s, after padding
const int NEAREST = 8;
const uint WEIGHT_ONE = 256u;

// The inputs as texel buffers of vec4s: lavapipe gathers texel fetches across the
// invocations, where it turns every storage-buffer load into a branchy loop over them.
layout(binding = 0) uniform samplerBuffer descriptors;  // [pixel][DIMS4]
layout(binding = 1) uniform samplerBuffer centres;      // [word][DIMS4]
layout(std430, binding = 2) writeonly buffer Words { uint words_out[]; };         // [pixel][8]
layout(std430, binding = 3) writeonly buffer Weights { uint weights_out[]; };     // [pixel][8]

layout(push_constant) uniform Push {
  uint pixels;
  int words;
  float sigma;
} p;

void main() {
  const uint pixel = gl_GlobalInvocationID.x;
  if (pixel >= p.pixels) return;
  const uint x = pixel * uint(DIMS4);

  // The descriptor is read once, into registers (DIMS4 is a constant, so the unrolled
  // loops index it with constants).
  vec4 descriptor[DIMS4];
  [[unroll]] for (int i = 0; i < DIMS4; ++i) descriptor[i] = texelFetch(descriptors, int(x) + i);
  float best_d2[NEAREST];
  uint best_word[NEAREST];
  [[unroll]] for (int j = 0; j < NEAREST; ++j) {
    best_d2[j] = uintBitsToFloat(0x7f800000u);  // +infinity
    best_word[j] = 0u;
  }
  for (int w = 0; w < p.words; ++w) {
    const uint c = uint(w) * uint(DIMS4);
    float d = 0.0;
    [[unroll]] for (int i = 0; i < DIMS4; ++i) {
      const vec4 diff = descriptor[i] - texelFetch(centres, int(c) + i);
      d += diff.x * diff.x;
      d += diff.y * diff.y;
      d += diff.z * diff.z;
      d += diff.w * diff.w;
    }
    // Insertion into the sorted list without a data-dependent index (which would put
    // the list in memory): entry j takes its left neighbour where d sorts before that
    // neighbour, d where it sorts between the two, else keeps its value. The same
    // order and tie rule as the reference's insertion (an equal distance goes after).
    [[unroll]] for (int j = NEAREST - 1; j > 0; --j) {
      const bool before_left = d < best_d2[j - 1], here = !before_left && d < best_d2[j];
      best_d2[j] = before_left ? best_d2[j - 1] : (here ? d : best_d2[j]);
      best_word[j] = before_left ? best_word[j - 1] : (here ? uint(w) : best_word[j]);
    }
    const bool first = d < best_d2[0];
    best_d2[0] = first ? d : best_d2[0];
    best_word[0] = first ? uint(w) : best_word[0];
  }

  const float inv_two_sigma2 = 1.0 / (2.0 * p.sigma * p.sigma);
  float weight[NEAREST];
  float total = 0.0;
  for (int j = 0; j < NEAREST; ++j) {
    weight[j] = exp(-(best_d2[j] - best_d2[0]) * inv_two_sigma2);
    total += weight[j];
  }
  const uint first = pixel * uint(NEAREST);
  uint rest = WEIGHT_ONE;
  for (int j = 1; j < NEAREST; ++j) {
    const uint q = uint(floor(weight[j] / total * float(WEIGHT_ONE) + 0.5));
    weights_out[first + uint(j)] = q;
    rest -= q;
  }
  weights_out[first] = rest;
  for (int j = 0; j < NEAREST; ++j) words_out[first + uint(j)] = best_word[j];
}
