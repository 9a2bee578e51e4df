#pragma once
// Shared by the tests: one Vulkan context per test process with the validation layer
// on, a fixture that fails any test during which the layer reported something, and
// seeded random inputs.

#include "host/vk/context.hpp"
#include "kernels_ref/integral.hpp"
#include "util/splitmix64.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace matchboost::testing {

// The device is the default choice, or MATCHBOOST_TEST_DEVICE (as `--device` takes it).
vk::Context& vulkan();

class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override { vulkan().take_validation_messages(); }
  void TearDown() override;
};

// Fast deterministic generator (SplitMix64) so multi-gigabyte inputs fill in seconds.
class Random {
 public:
  explicit Random(std::uint64_t seed) : generator_(seed) {}
  std::uint64_t next() { return generator_.next(); }
  // Uniform in [lo, hi] (inclusive), for ranges far below 2^64 (the modulo's bias is
  // negligible there).
  std::int64_t uniform(std::int64_t lo, std::int64_t hi) {
    return lo + static_cast<std::int64_t>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  codebook::SplitMix64 generator_;
};

ChannelPlanes random_planes(int width, int height, int channels, std::int64_t lo, std::int64_t hi, std::uint64_t seed);

}  // namespace matchboost::testing
