#version 450
// Semi-global matching, one path direction (dx, dy) over one band of rows: the integer
// min-plus recurrence of kernels_ref/sgm.hpp along every path line of the band, each
// L_r added to the summed volume S. Bit for bit the reference: the same integer
// arithmetic, and S's additions are exact (S stays below 2^16), so their order does not
// matter.
//
// One workgroup per path line, its LANES invocations sharing the disparities (lane t
// takes t, t + LANES, ...): libSGM's layout, a scanline per group. Each step along the
// line reads the previous pixel's L_r from shared memory (double-buffered, so one
// barrier a step) and the previous minimum from the lanes' partial minima. Lines of a
// band: for horizontal paths, its rows; otherwise the lines entering through the band's
// first row (in path order) and, for diagonals, through the side column. A line
// entering through the first row continues the previous band's line from `carry_in`
// (L_r of the row before, written as `carry_out` by the band before); the band's last
// row is written to `carry_out` for the next.
//
// Bytes (costs, intensities) are packed four to a uint, S's uint16 values two to a
// uint, element i in bits 8 (i % 4) or 16 (i % 2) as a little-endian host stores them.

layout(local_size_x_id = 0) in;
layout(constant_id = 0) const uint LANES = 16;
layout(constant_id = 1) const uint PER_LANE = 8;  // disparities per lane: LANES * PER_LANE >= D

layout(std430, binding = 0) readonly buffer Cost { uint cost[]; };     // [(y - y_begin) * W + x][D] bytes, from cost_base
layout(std430, binding = 1) readonly buffer Grey { uint grey[]; };     // [y * W + x] bytes
layout(std430, binding = 2) buffer Sum { uint sum[]; };                // [(y - y_begin) * W + x][D] uint16, from sum_base
layout(std430, binding = 3) readonly buffer CarryIn { uint carry_in[]; };  // [x][D] L_r
layout(std430, binding = 4) writeonly buffer CarryOut { uint carry_out[]; };

layout(push_constant) uniform Push {
  int width, height, disparities;
  int p1, p2;
  int dx, dy;
  int y_begin, y_end;   // the band
  uint cost_base;       // byte index of (x 0, y_begin, k 0) in the cost binding
  uint sum_base;        // uint16 index of the same in the sum binding
  uint continues;       // 1: carry_in holds the row before the band (in path order)
} p;

shared uint line_cost[2][LANES * PER_LANE];  // L_r at the previous step, double-buffered
shared uint lane_minimum[2][LANES];

uint byte_at(uint index_in_binding) { return (cost[index_in_binding >> 2] >> (8u * (index_in_binding & 3u))) & 0xFFu; }
int intensity(int x, int y) {
  const uint i = uint(y * p.width + x);
  return int((grey[i >> 2] >> (8u * (i & 3u))) & 0xFFu);
}

void main() {
  const uint lane = gl_LocalInvocationID.x;
  const int line = int(gl_WorkGroupID.x);
  const int D = p.disparities;
  const int rows = p.y_end - p.y_begin;
  const bool horizontal = p.dy == 0;
  // The band's first and last rows in path order.
  const int first_row = p.dy >= 0 ? p.y_begin : p.y_end - 1;
  const int last_row = p.dy >= 0 ? p.y_end - 1 : p.y_begin;

  // Where the line enters the band and how many pixels it crosses there.
  int x, y, steps;
  bool from_carry = false;
  if (horizontal) {
    y = first_row + (p.dy >= 0 ? line : -line);
    if (line >= rows) return;
    x = p.dx >= 0 ? 0 : p.width - 1;
    steps = p.width;
  } else if (line < p.width) {  // through the first row
    x = line;
    y = first_row;
    steps = p.dx == 0 ? rows : min(rows, p.dx > 0 ? p.width - x : x + 1);
    from_carry = p.continues != 0u && x - p.dx >= 0 && x - p.dx < p.width;
  } else {  // through the side column, below (in path order) the first row
    const int i = line - p.width + 1;
    if (p.dx == 0 || i >= rows) return;
    x = p.dx > 0 ? 0 : p.width - 1;
    y = first_row + i * p.dy;
    steps = min(rows - i, p.width);
  }

  // The previous pixel's L_r and its minimum, when the line continues from carry_in.
  uint lowest = 0u;
  if (from_carry) {
    uint mine = 0xFFFFFFFFu;
    for (uint j = 0u; j < PER_LANE; ++j) {
      const int k = int(lane + j * LANES);
      if (k < D) {
        const uint l = carry_in[uint((x - p.dx) * D + k)];
        line_cost[0][k] = l;
        mine = min(mine, l);
      }
    }
    lane_minimum[0][lane] = mine;
    barrier();
    lowest = 0xFFFFFFFFu;
    for (uint t = 0u; t < LANES; ++t) lowest = min(lowest, lane_minimum[0][t]);
  }
  bool has_previous = from_carry;

  for (int s = 0; s < steps; ++s) {
    const uint previous = uint(s & 1), current = previous ^ 1u;
    const uint pixel_in_band = uint((y - p.y_begin) * p.width + x);
    uint p2 = 0u;
    if (has_previous) {
      const int step = abs(intensity(x, y) - intensity(x - p.dx, y - p.dy));
      p2 = uint(max(p.p1, p.p2 / max(1, step)));
    }
    uint mine = 0xFFFFFFFFu;
    for (uint j = 0u; j < PER_LANE; ++j) {
      const int k = int(lane + j * LANES);
      if (k >= D) break;
      const uint element = pixel_in_band * uint(D) + uint(k);
      uint l = byte_at(p.cost_base + element);
      if (has_previous) {
        uint best = min(line_cost[previous][k], lowest + p2);
        if (k > 0) best = min(best, line_cost[previous][k - 1] + uint(p.p1));
        if (k + 1 < D) best = min(best, line_cost[previous][k + 1] + uint(p.p1));
        l += best - lowest;
      }
      line_cost[current][k] = l;
      mine = min(mine, l);
      const uint at = p.sum_base + element;
      atomicAdd(sum[at >> 1], l << (16u * (at & 1u)));
      if (!horizontal && y == last_row) carry_out[uint(x * D + k)] = l;
    }
    lane_minimum[current][lane] = mine;
    barrier();
    lowest = 0xFFFFFFFFu;
    for (uint t = 0u; t < LANES; ++t) lowest = min(lowest, lane_minimum[current][t]);
    has_previous = true;
    x += p.dx;
    y += p.dy;
  }
}
