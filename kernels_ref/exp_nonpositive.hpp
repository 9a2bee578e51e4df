#pragma once
// exp(t) for t <= 0 in float, written so that a loop over it compiles to SIMD code on the
// baseline x86-64 target (SSE2: no vector exp in libm without -ffast-math, no roundps).
// The mean-field softmax evaluates it for every pixel and label of every iteration.
//
// t = n ln 2 + r with n = round(t / ln 2), |r| <= ln 2 / 2, and exp(t) = 2^n e^r:
//  - n is rounded by the 1.5 x 2^23 shift (exact under round-to-nearest for |x| < 2^22);
//  - r is taken with ln 2 in two parts (Cody & Waite): the leading part has 9 significant
//    bits, so n x ln2_hi is exact for |n| <= 128 and so is t - n x ln2_hi;
//  - e^r is the degree-7 Taylor polynomial, whose truncation error r^8/8! e^|r| is below
//    8e-9 relative on |r| <= ln 2 / 2, under a tenth of float's 6e-8 rounding unit;
//  - 2^n is built in the exponent bits.
// Error against exp in double: at most 1.22 ulps over every float of [-87, 0] (measured
// once; the ExpNonpositive test sweeps every 61st of them against 1.5).
// Below -87, where 2^n leaves float's normal range (exp(-87) = 1.6e-38), it returns 0,
// and so for t = -inf. t must not be NaN (its conversion to an integer is undefined).

#include "kernels_ref/masked_select.hpp"

#include <bit>
#include <cstdint>

namespace matchboost {

inline constexpr float kExpNonpositiveFloor = -87.0f;

inline float exp_nonpositive(float t) {
  constexpr float kLog2e = 1.44269504f;
  constexpr float kLn2Hi = 0.693359375f;     // 355 / 512
  constexpr float kLn2Lo = -2.12194440e-4f;  // ln 2 - kLn2Hi
  constexpr float kRoundShift = 12582912.0f;  // 1.5 x 2^23
  const bool in_range = !(t < kExpNonpositiveFloor);
  const float clamped = masked_select(in_range, t, kExpNonpositiveFloor);
  const float n = (clamped * kLog2e + kRoundShift) - kRoundShift;
  const float r = (clamped - n * kLn2Hi) - n * kLn2Lo;
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const float two_to_n = std::bit_cast<float>((static_cast<std::int32_t>(n) + 127) << 23);
  return p * masked_select(in_range, two_to_n, 0.0f);
}

}  // namespace matchboost
