// The multiply-and-shift division the lattice shaders use (host/vk/shader_division.hpp,
// shaders/include/division.inc), against integer division.
#include "host/vk/shader_division.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace matchboost {
namespace {

TEST(ShaderDivision, EqualsIntegerDivisionBelowTwoToThe31) {
  std::vector<std::uint32_t> divisors;
  for (std::uint32_t d = 1; d <= 300; ++d) divisors.push_back(d);
  for (std::uint32_t d : {511u, 512u, 513u, 4095u, 65535u, 65536u, 65537u, 1000003u, (1u << 30) + 1u, (1u << 31) - 1u, 1u << 31})
    divisors.push_back(d);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> any(0, (1u << 31) - 1u);
  for (const std::uint32_t d : divisors) {
    const vk::ShaderDivision division(d);
    // Around multiples of d, where an estimate off by one shows first, and at random.
    std::vector<std::uint32_t> dividends = {0u, 1u, (1u << 31) - 1u, (1u << 31) - 2u};
    for (std::uint64_t q : {1ull, 2ull, 3ull, 1000ull, ((1ull << 31) - 1) / d, ((1ull << 31) - 1) / d - 1})
      for (std::int64_t delta = -1; delta <= 1; ++delta) {
        const std::int64_t n = static_cast<std::int64_t>(q * d) + delta;
        if (n >= 0 && n < (std::int64_t{1} << 31)) dividends.push_back(static_cast<std::uint32_t>(n));
      }
    for (int k = 0; k < 2000; ++k) dividends.push_back(any(rng));
    for (const std::uint32_t n : dividends) ASSERT_EQ(division.quotient(n), n / d) << n << " / " << d;
  }
}

TEST(ShaderDivision, RefusesZero) {
  EXPECT_THROW(vk::ShaderDivision(0), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
