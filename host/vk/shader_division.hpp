#pragma once
// Division by a number the host knows but the shader does not (a push constant), as a
// multiply and a shift: shaders/include/division.inc. lavapipe runs a per-invocation
// integer division lane by lane (one scalar divide each); a multiply-high is one vector
// operation. Exact for every dividend below 2^31 and every divisor >= 1.
//
// With s = ceil(log2 d) and magic = ceil(2^(31 + s) / d) (< 2^32 for every d >= 1, as
// 2^(s - 1) < d unless d is a power of two, where magic = 2^31), floor(n * magic /
// 2^(31 + s)) = floor(n / d): the excess n * e / (d 2^(31 + s)), e = magic * d - 2^(31 + s)
// < d <= 2^s, stays below 1/d for n < 2^31.

#include <cstdint>
#include <stdexcept>

namespace matchboost::vk {

struct ShaderDivision {
  std::uint32_t divisor = 1;
  std::uint32_t magic = 0;  // unused for divisor 1
  std::uint32_t shift = 0;  // 31 + s - 32

  explicit ShaderDivision(std::uint32_t d) : divisor(d) {
    if (d == 0) throw std::invalid_argument("shader division by zero");
    if (d == 1) return;
    std::uint32_t s = 0;
    while ((std::uint64_t{1} << s) < d) ++s;
    magic = static_cast<std::uint32_t>(((std::uint64_t{1} << (31 + s)) + d - 1) / d);
    shift = s - 1;
  }

  // What the shader computes, for tests: n / divisor for n < 2^31.
  std::uint32_t quotient(std::uint32_t n) const {
    if (divisor == 1) return n;
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(n) * magic) >> 32) >> shift;
  }
};

}  // namespace matchboost::vk
