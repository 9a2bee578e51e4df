#pragma once
// C++ side of the helpers shared with the shaders: box sums (shaders/include/box_sum.inc)
// and the stump rule (shaders/include/stump.inc).

#include <cmath>
#include <cstdint>
#include <span>

namespace matchboost::box {

using uint = std::uint32_t;
inline int clamp(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }
inline int min(int a, int b) { return a < b ? a : b; }
inline int max(int a, int b) { return a > b ? a : b; }
inline float abs(float v) { return std::fabs(v); }  // GLSL's abs(float), not C's int abs

#define MB_FUNC inline
#include "box_sum.inc"
#include "stump.inc"
#undef MB_FUNC

// Sum over `b` of one integral-image plane of a grid `width` wide (the four-corner rule
// of box_sum.inc).
inline int box_sum(std::span<const std::uint32_t> plane, int width, Box b) { return MB_BOX_SUM(plane, 0u, width, b); }

}  // namespace matchboost::box
