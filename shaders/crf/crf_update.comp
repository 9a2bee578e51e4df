#version 450
// Mean-field update of the stereo CRF: Q_i(l) = softmax_l(-U_i(l) + w M_i(l)), in float
// as the reference (kernels_ref/mean_field.cpp, mean_field_update). Labels of
// +inf unary get 0; a pixel with every label excluded gets the uniform distribution.
// Per pixel it also writes the largest change of its marginals (for the convergence
// test) and the label of largest marginal (ties: the smaller label), which the host's
// plane fit reads.
//
// One invocation per pixel of the bound chunk; three passes over the labels (the host
// checks 3 x labels against the device's loop budget).

layout(local_size_x = 64) in;

struct Decision {
  float change;
  int label;
};

// Read-only inputs as texel buffers (see lattice_splat.comp).
layout(binding = 0) uniform samplerBuffer unary;     // [pixel - first][labels]
layout(binding = 1) uniform samplerBuffer messages;  // [pixel - first][labels]
layout(std430, binding = 2) buffer Marginals { float q[]; };                // [pixel - first][labels]
layout(std430, binding = 3) writeonly buffer Decisions { Decision decisions[]; };  // [pixel - first]

layout(push_constant) uniform Push {
  uint pixels;  // in this chunk
  int labels;
  float weight;
  uint use_messages;  // 0: the unary alone (the initial marginals)
} p;

float energy(uint at) {
  const float u = texelFetch(unary, int(at)).r;
  if (isinf(u)) return u;
  return p.use_messages != 0u ? u - p.weight * texelFetch(messages, int(at)).r : u;
}

void main() {
  const uint k = gl_GlobalInvocationID.x;
  if (k >= p.pixels) return;
  const uint first = k * uint(p.labels);
  float least = uintBitsToFloat(0x7f800000u);  // +infinity
  for (int l = 0; l < p.labels; ++l) least = min(least, energy(first + uint(l)));
  const bool excluded = isinf(least);
  float total = 0.0;
  for (int l = 0; l < p.labels; ++l) {
    const float e = energy(first + uint(l));
    total += excluded ? 1.0 : isinf(e) ? 0.0 : exp(-(e - least));
  }
  float change = 0.0, best_q = -1.0;
  int best = 0;
  for (int l = 0; l < p.labels; ++l) {
    const uint at = first + uint(l);
    const float e = energy(at);
    const float updated = (excluded ? 1.0 : isinf(e) ? 0.0 : exp(-(e - least))) / total;
    change = max(change, abs(updated - q[at]));
    q[at] = updated;
    if (updated > best_q) {
      best_q = updated;
      best = l;
    }
  }
  decisions[k] = Decision(change, best);
}
