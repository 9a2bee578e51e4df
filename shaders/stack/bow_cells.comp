#version 450
// Bags of visual words on the cell grid: every pixel adds its soft-assignment weights
// to its cell's histogram bins, for the words in [first_word, first_word + word_count).
// The histograms (cleared beforehand) are then summed into integral images by
// integral_columns / integral_rows at cell size 1. Reference: kernels_ref/bow_cells.cpp.
//
// Scattered adds use integer atomics, which are exact and commutative, so the result is
// the same bits whatever order the device runs the pixels in.

layout(local_size_x = 64) in;
const uint NEAREST = 8u;

// The bound ranges start at pixel first_pixel (the host splits long images so every
// binding fits the device's limit).
layout(std430, binding = 0) readonly buffer Words { uint words[]; };      // [pixel - first_pixel][8]
layout(std430, binding = 1) readonly buffer Weights { uint weights[]; };  // [pixel - first_pixel][8]
layout(std430, binding = 2) buffer Histograms { uint bins[]; };           // [word - first_word][gy][gx]

layout(push_constant) uniform Push {
  int width;
  int height;
  int cell;
  int grid_width;
  int grid_height;
  uint first_word;
  uint word_count;
  uint first_pixel;
  uint pixel_count;
} p;

void main() {
  const uint local = gl_GlobalInvocationID.x;
  if (local >= p.pixel_count) return;
  const uint pixel = p.first_pixel + local;
  const uint x = pixel % uint(p.width), y = pixel / uint(p.width);
  const uint cell = (y / uint(p.cell)) * uint(p.grid_width) + x / uint(p.cell);
  const uint plane = uint(p.grid_width) * uint(p.grid_height);
  for (uint j = 0u; j < NEAREST; ++j) {
    const uint word = words[local * NEAREST + j] - p.first_word;  // wraps for words below the range
    if (word < p.word_count) atomicAdd(bins[word * plane + cell], weights[local * NEAREST + j]);
  }
}
