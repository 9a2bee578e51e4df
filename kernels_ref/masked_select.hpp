#pragma once
// keep ? a : b for floats through integer masks. Under GCC's default -ftrapping-math a
// float select that feeds or follows arithmetic becomes a branch, which keeps the loop
// around it scalar; the masks let it compile to SIMD code. Same result as the select.

#include <bit>
#include <cstdint>

namespace matchboost {

inline float masked_select(bool keep, float a, float b) {
  const std::int32_t mask = -static_cast<std::int32_t>(keep);  // all ones or 0
  return std::bit_cast<float>((std::bit_cast<std::int32_t>(a) & mask) | (std::bit_cast<std::int32_t>(b) & ~mask));
}

}  // namespace matchboost
