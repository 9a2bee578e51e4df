#version 450
// Copies per-cell sums to the pixels: for every pixel (x, y) of a band of rows and every
// candidate c whose x2 lies inside the image, adds the sum of the pixel's cell at the
// cell offset candidate c has from the pixel's place in its cell. The bag-of-words
// stumps are evaluated once per cell and cell offset (a stump reads only the two
// cells), then spread with this. Reference: kernels_ref/cell_candidates.hpp
// (add_cell_sums); int32 additions wrap as there.
//
// An invocation per candidate; the pixel and the row are the workgroup's, so the cell
// arithmetic (divisions by the cell size) is the same in every invocation of a
// workgroup, and the read-only inputs are texel buffers (lavapipe scalarises per-lane
// divisions and storage-buffer loads, see stumps_stereo.comp).

layout(local_size_x = 64) in;

layout(binding = 0) uniform isamplerBuffer cell_sums;     // [cell row - cell_row_begin][cell column][offset]
layout(binding = 1) uniform usamplerBuffer offset_index;  // [(ry * cell + rx) * candidates + c]
layout(binding = 2) uniform isamplerBuffer candidates;    // (dx, dy)
layout(std430, binding = 3) buffer Accumulator { int acc[]; };  // [row - row_begin][x][candidate]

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
  const int c = int(gl_GlobalInvocationID.x);
  const int x = int(gl_WorkGroupID.y);
  const int row = int(gl_WorkGroupID.z), y = p.row_begin + row;
  if (c >= p.candidate_count) return;
  const ivec2 x2 = ivec2(x, y) + texelFetch(candidates, c).xy;
  if (x2.x < 0 || x2.y < 0 || x2.x >= p.width || x2.y >= p.height) return;
  const int place = (y % p.cell) * p.cell + x % p.cell;
  const int cell_at = (y / p.cell - p.cell_row_begin) * p.grid_width + x / p.cell;
  const uint offset = texelFetch(offset_index, place * p.candidate_count + c).r;
  acc[(uint(row) * uint(p.width) + uint(x)) * uint(p.candidate_count) + uint(c)] +=
      texelFetch(cell_sums, int(uint(cell_at) * uint(p.offset_count) + offset)).r;
}
