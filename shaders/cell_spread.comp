#version 450
// Copies per-cell sums to the pixels: for every pixel (x, y) of a band of rows and every
// candidate c whose x2 lies inside the image, adds the sum of the pixel's cell at the
// cell offset candidate c has from the pixel's place in its cell. The bag-of-words
// stumps are evaluated once per cell and cell offset (a stump reads only the two
// cells), then spread with this. Reference: kernels_ref/cell_candidates.hpp
// (add_cell_sums); int32 additions wrap as there.

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer CellSums { int cell_sums[]; };  // [cell row - cell_row_begin][cell column][offset]
layout(std430, binding = 1) readonly buffer OffsetIndex { uint offset_index[]; };  // [(ry * cell + rx) * candidates + c]
layout(std430, binding = 2) readonly buffer Candidates { ivec2 candidates[]; };   // (dx, dy)
layout(std430, binding = 3) buffer Accumulator { int acc[]; };                    // [row - row_begin][x][candidate]

layout(push_constant) uniform Push {
  int width;
  int height;
  int grid_width;
  int cell;
  int candidate_count;
  int offset_count;
  int row_begin;
  int cell_row_begin;
} p;

void main() {
  const uint item = gl_GlobalInvocationID.x;  // x * candidates + c
  if (item >= uint(p.width) * uint(p.candidate_count)) return;
  const int x = int(item / uint(p.candidate_count)), c = int(item % uint(p.candidate_count));
  const int row = int(gl_GlobalInvocationID.y), y = p.row_begin + row;
  const ivec2 x2 = ivec2(x, y) + candidates[c];
  if (x2.x < 0 || x2.y < 0 || x2.x >= p.width || x2.y >= p.height) return;
  const uint place = uint((y % p.cell) * p.cell + x % p.cell);
  const uint cell_at = uint(y / p.cell - p.cell_row_begin) * uint(p.grid_width) + uint(x / p.cell);
  acc[uint(row) * uint(p.width) * uint(p.candidate_count) + item] +=
      cell_sums[cell_at * uint(p.offset_count) + offset_index[place * uint(p.candidate_count) + uint(c)]];
}
