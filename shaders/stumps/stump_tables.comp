#version 450
#extension GL_GOOGLE_include_directive : require
// First pass of the stereo stump evaluation (second: stumps_stereo.comp): for a block of
// stumps of one representation and a band of rows, the box sums of each stump's
// rectangle at every pixel of both images, as floats. The rectangle is cropped to the
// rows of the common window (for stereo both positions share the row, so those rows
// are the same at x1 and x2). Where a column of it falls outside the grid the entry is
// 0 and unused, as are the padding entries of the layout below: the second pass knows
// those pixels from the rectangle, and the border pass evaluates their candidates by the
// reference's rule (no NaN is relied on: devices need not keep it).
// Reference: kernels_ref/stumps.cpp (these are its box sums over the common window
// wherever the window is the y-cropped rectangle). Like the second pass it runs at cell
// 1 (pixels, or a bag of words' grid of cells), so a position is its grid column.

#define MB_FUNC
#include "box_sum.inc"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int BLOCK = 1;  // stumps the uniform buffer holds

#include "stump_struct.inc"

// Read-only inputs as texel and uniform buffers (see stumps_stereo.comp).
layout(binding = 0) uniform usamplerBuffer sums1;
layout(binding = 1) uniform usamplerBuffer sums2;
#define SUMS1(i) texelFetch(sums1, int(i)).r
#define SUMS2(i) texelFetch(sums2, int(i)).r
layout(std140, binding = 2) uniform Stumps { Stump stumps[BLOCK]; };
// Per stump and row: image 1's entries (x at x), then image 2's (x2 at x2 + shift), each
// row a whole number of vec4s, so that the second pass reads them four at a time
// (host/stumps/stumps_device_stereo.cpp has the layout).
layout(std430, binding = 3) writeonly buffer Tables { float tables[]; };
// Per stump, row and image: the column sums C(c) = I(c, y1) - I(c, y0) over the
// y-cropped rectangle's rows, c in [0, width], so that the border pass reads a cropped
// box in two fetches, C(x1) - C(x0), instead of four (wrapping like the box sums).
layout(std430, binding = 4) writeonly buffer Columns { uint columns[]; };

layout(push_constant) uniform Push {
  int width;  // of the grid
  int height;
  int row_begin;
  int rows;
  int shift;        // where image 2's row starts, see above
  int row1_floats;  // entries per stump and row of image 1 (a multiple of 4)
  int row2_floats;  // of image 2 (a multiple of 4, at least row1_floats)
  int invocations;  // per row: at least row2_floats and width + 1 + the block's largest left extent
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x);  // a position, for x < width
  if (x >= p.invocations) return;
  const int row = int(gl_GlobalInvocationID.y);
  const uint s = gl_WorkGroupID.z;  // one stump per workgroup layer
  const Stump st = stumps[s];
  const int py = p.row_begin + row;
  const BoxRect r = BoxRect(st.x0, max(st.y0, -py), st.x1, min(st.y1, p.height - py));
  const bool inside = r.y0 < r.y1 && r.x0 < r.x1 && x < p.width && x >= -r.x0 && x <= p.width - r.x1;
  // The corners at clamped columns, read in every invocation: the left ones give the
  // column sums at x + x0.
  const Box b = box_at(x, py, r, p.width, p.height);
  const uint base = st.channel * uint(p.width + 1) * uint(p.height + 1);
  const uint top_left = integral_index(base, p.width, b.x0, b.y0), top_right = integral_index(base, p.width, b.x1, b.y0);
  const uint bottom_left = integral_index(base, p.width, b.x0, b.y1), bottom_right = integral_index(base, p.width, b.x1, b.y1);
  const uint tl1 = SUMS1(top_left), bl1 = SUMS1(bottom_left), tl2 = SUMS2(top_left), bl2 = SUMS2(bottom_left);
  const float f1 = inside ? float(box_sum_from_corners(tl1, SUMS1(top_right), bl1, SUMS1(bottom_right))) : 0.0;
  const float f2 = inside ? float(box_sum_from_corners(tl2, SUMS2(top_right), bl2, SUMS2(bottom_right))) : 0.0;
  if (x < p.row2_floats) {
    // Every entry of both rows is written once: positions by their own invocation,
    // image 2's first `shift` entries by invocations width .. width + shift - 1, the
    // padding by the invocations at its index.
    const uint at = (s * uint(p.rows) + uint(row)) * uint(p.row1_floats + p.row2_floats);
    if (x < p.row1_floats) tables[at + uint(x)] = f1;
    const int entry2 = x < p.width ? x + p.shift : x < p.width + p.shift ? x - p.width : x;
    tables[at + uint(p.row1_floats + entry2)] = f2;
  }
  // Column x + x0, written by this invocation alone; the invocations reach every column
  // a window of the border pass can start or end at, [max(0, x0), width].
  const int column = x + st.x0;
  if (column >= 0 && column <= p.width) {
    const uint at = ((s * uint(p.rows) + uint(row)) * 2u) * uint(p.width + 1) + uint(column);
    columns[at] = bl1 - tl1;
    columns[at + uint(p.width + 1)] = bl2 - tl2;
  }
}
