// Soft assignment: the shader against the reference, and the reference against hand
// computation.

#include "host/stack/soft_assign.hpp"
#include "host/stack/soft_assign_fast.hpp"
#include "kernels_ref/soft_assign.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace matchboost {
namespace {

using testing::vulkan;

std::vector<float> random_floats(std::size_t n, float lo, float hi, std::uint64_t seed) {
  testing::Random random(seed);
  std::vector<float> v(n);
  for (float& x : v) x = lo + (hi - lo) * static_cast<float>(random.next() >> 40) / static_cast<float>(1 << 24);
  return v;
}

TEST(SoftAssignReference, HandComputedOneDimensionalCase) {
  // Words at 0, 1, ..., 9 on a line; the descriptor 2.2 ranks them 2, 3, 1, 4, 0, 5, 6, 7.
  std::vector<float> centres(10);
  std::iota(centres.begin(), centres.end(), 0.0f);
  const std::vector<float> x{2.2f};
  const SoftAssignment a = soft_assign_ref(x, 1, {10, 1, centres}, {1.0f});
  EXPECT_EQ(a.words, (std::vector<std::uint32_t>{2, 3, 1, 4, 0, 5, 6, 7}));
  // w_j ∝ exp(-(d_j² - d_0²) / 2) with d = 0.2, 0.8, 1.2, 1.8, 2.2, 2.8, 3.8, 4.8.
  const double d[] = {0.2, 0.8, 1.2, 1.8, 2.2, 2.8, 3.8, 4.8};
  double total = 0.0, w[8];
  for (int j = 0; j < 8; ++j) total += w[j] = std::exp(-(d[j] * d[j] - d[0] * d[0]) / 2.0);
  std::uint32_t sum_of_rest = 0;
  for (int j = 1; j < 8; ++j) {
    const auto expected = static_cast<std::uint32_t>(std::floor(w[j] / total * 256.0 + 0.5));
    EXPECT_EQ(a.weights[static_cast<std::size_t>(j)], expected) << "weight " << j;
    sum_of_rest += expected;
  }
  EXPECT_EQ(a.weights[0], 256u - sum_of_rest);
}

TEST(SoftAssignReference, KernelWeightsSumToOneBeforeQuantization) {
  testing::Random random(11);
  for (int trial = 0; trial < 1000; ++trial) {
    float d2[kNearestWords], w[kNearestWords];
    float acc = static_cast<float>(random.uniform(0, 1000)) * 0.01f;
    for (float& d : d2) d = (acc += static_cast<float>(random.uniform(0, 1000)) * 0.01f);
    kernel_weights(d2, 0.5f + static_cast<float>(trial) * 0.01f, w);
    // float sum of 8 terms, each with relative rounding error <= 2^-24 from the division.
    EXPECT_NEAR(std::accumulate(w, w + kNearestWords, 0.0), 1.0, 1e-6);
    for (int j = 1; j < kNearestWords; ++j) EXPECT_LE(w[j], w[j - 1]);
    std::uint32_t q[kNearestWords];
    quantize_weights(w, q);
    EXPECT_EQ(std::accumulate(q, q + kNearestWords, 0u), kWeightOne);
  }
}

struct AssignCase {
  int words, dims, pixels;
};

class SoftAssignEquivalence : public testing::VulkanTest, public ::testing::WithParamInterface<AssignCase> {};

// The device ranks words by the same float distances; its distances can differ from
// the reference's by a few ulp (the compiler may fuse multiply-adds differently), so a
// pixel whose 8th and 9th words (or two ranked words) are within that of each other
// may rank them differently: a near-tie. Weights come from exp(), which Vulkan allows
// to be a few ulp off, so a quantized weight on a rounding boundary may differ by one
// step of 1/256; near-tie pixels are checked for being genuine ties instead.
TEST_P(SoftAssignEquivalence, DeviceMatchesReferenceUpToNearTies) {
  const AssignCase c = GetParam();
  const std::vector<float> centres = random_floats(static_cast<std::size_t>(c.words * c.dims), -1.0f, 1.0f, 1u);
  const std::vector<float> x = random_floats(static_cast<std::size_t>(c.pixels * c.dims), -1.0f, 1.0f, 2u);
  const WordCentres codebook{c.words, c.dims, centres};
  const SoftAssignParams params{estimate_bandwidth(x, c.dims, codebook)};
  const SoftAssignment ref = soft_assign_ref(x, c.dims, codebook, params);
  SoftAssignKernel kernel(vulkan());
  const SoftAssignment gpu = kernel.run(x, c.dims, codebook, params);
  ASSERT_EQ(gpu.words.size(), ref.words.size());

  int near_ties = 0;
  for (int p = 0; p < c.pixels; ++p) {
    const std::size_t first = static_cast<std::size_t>(p) * kNearestWords;
    std::uint32_t gpu_sum = 0;
    for (int j = 0; j < kNearestWords; ++j) gpu_sum += gpu.weights[first + static_cast<std::size_t>(j)];
    ASSERT_EQ(gpu_sum, kWeightOne) << "pixel " << p;
    bool same_words = true;
    for (int j = 0; j < kNearestWords; ++j) same_words &= gpu.words[first + static_cast<std::size_t>(j)] == ref.words[first + static_cast<std::size_t>(j)];
    if (same_words) {
      for (int j = 0; j < kNearestWords; ++j) {
        const auto a = static_cast<int>(gpu.weights[first + static_cast<std::size_t>(j)]);
        const auto b = static_cast<int>(ref.weights[first + static_cast<std::size_t>(j)]);
        EXPECT_LE(std::abs(a - b), j == 0 ? kNearestWords - 1 : 1) << "pixel " << p << " weight " << j;
      }
      continue;
    }
    // A different ranking must be a near-tie: each word the device chose at rank j is
    // (by the reference's own distances) as close as the reference's word at rank j.
    ++near_ties;
    const float* xp = x.data() + static_cast<std::size_t>(p * c.dims);
    for (int j = 0; j < kNearestWords; ++j) {
      const float dg = squared_distance(xp, centres.data() + gpu.words[first + static_cast<std::size_t>(j)] * static_cast<std::size_t>(c.dims), c.dims);
      const float dr = squared_distance(xp, centres.data() + ref.words[first + static_cast<std::size_t>(j)] * static_cast<std::size_t>(c.dims), c.dims);
      EXPECT_NEAR(dg, dr, 1e-5f * dr + 1e-6f) << "pixel " << p << " rank " << j << " is not a near-tie";
    }
  }
  EXPECT_LE(near_ties, c.pixels / 100) << "near-ties should be rare";
}

INSTANTIATE_TEST_SUITE_P(Sizes, SoftAssignEquivalence,
                         ::testing::Values(AssignCase{8, 1, 500}, AssignCase{64, 17, 3000}, AssignCase{512, 16, 2000},
                                           AssignCase{512, 80, 1000}, AssignCase{512, 128, 1000}));

TEST_F(SoftAssignEquivalence, ChunkedPassesGiveTheSameResult) {
  const std::vector<float> centres = random_floats(32 * 8, -1.0f, 1.0f, 3u);
  const std::vector<float> x = random_floats(1000 * 8, -1.0f, 1.0f, 4u);
  const WordCentres codebook{32, 8, centres};
  SoftAssignKernel whole(vulkan()), chunked(vulkan(), /*binding_limit=*/64 * 8 * sizeof(float));  // 64 pixels a pass
  const SoftAssignment a = whole.run(x, 8, codebook, {0.5f});
  const SoftAssignment b = chunked.run(x, 8, codebook, {0.5f});
  EXPECT_EQ(a.words, b.words);
  EXPECT_EQ(a.weights, b.weights);
}

// Binary descriptors (like LTP codes) make exact distance ties common: distances are
// small integers, exact in float on both paths, so the ranking, tie rule (lower word
// first) and weights must agree exactly.
TEST_F(SoftAssignEquivalence, BinaryDescriptorsWithExactTiesAgreeExactly) {
  const int words = 64, dims = 32, pixels = 2000;
  testing::Random random(12);
  std::vector<float> centres(static_cast<std::size_t>(words * dims)), x(static_cast<std::size_t>(pixels * dims));
  for (float& v : centres) v = static_cast<float>(random.uniform(0, 1));
  for (float& v : x) v = static_cast<float>(random.uniform(0, 1));
  const WordCentres codebook{words, dims, centres};
  const SoftAssignment ref = soft_assign_ref(x, dims, codebook, {2.0f});
  SoftAssignKernel kernel(vulkan());
  const SoftAssignment gpu = kernel.run(x, dims, codebook, {2.0f});
  EXPECT_EQ(gpu.words, ref.words);
  // Equal integer distances give equal exp() arguments on both paths; exp() itself may
  // differ by a few ulp on the device, so a weight may move by one 1/256 step.
  for (std::size_t i = 0; i < ref.weights.size(); ++i)
    ASSERT_LE(std::abs(static_cast<int>(gpu.weights[i]) - static_cast<int>(ref.weights[i])), i % 8 == 0 ? 7 : 1) << i;
}

TEST_F(SoftAssignEquivalence, BadInputIsRejectedOnBothPaths) {
  SoftAssignKernel kernel(vulkan());
  const auto both_throw = [&](std::span<const float> x, int dims, const WordCentres& codebook, float sigma) {
    EXPECT_THROW(soft_assign_ref(x, dims, codebook, {sigma}), std::invalid_argument);
    EXPECT_THROW(kernel.run(x, dims, codebook, {sigma}), std::invalid_argument);
  };
  const std::vector<float> few(4 * 2, 0.0f), x(10, 0.0f), enough(16 * 2, 0.0f);
  both_throw(x, 2, {4, 2, few}, 1.0f);        // 4 < 8 words
  both_throw(x, 3, {16, 2, enough}, 1.0f);    // descriptor and codebook dims differ
  both_throw(x, 2, {16, 2, enough}, 0.0f);    // sigma
  both_throw(x, 2, {16, 2, enough}, INFINITY);
  std::vector<float> nan_x = x;
  nan_x[3] = NAN;
  both_throw(nan_x, 2, {16, 2, enough}, 1.0f);  // would silently rank as word 0
  std::vector<float> nan_centres = enough;
  nan_centres[5] = NAN;
  both_throw(x, 2, {16, 2, nan_centres}, 1.0f);
}

// The fast CPU path runs the reference's float operations in the same order, so it must
// agree bit for bit: word counts that are and are not multiples of the 8-word blocks,
// both compiled variants, and exact ties (integer-valued descriptors) for the rank rule.
TEST(SoftAssignFastCpu, EqualsReferenceBitForBit) {
  struct Case {
    int words, dims, pixels;
    bool integers;
  };
  for (const Case c : {Case{512, 17, 300, false}, Case{37, 13, 500, false}, Case{8, 1, 200, false}, Case{64, 32, 800, true},
                       Case{45, 3, 800, true}}) {
    testing::Random random(static_cast<std::uint64_t>(c.words * 131 + c.dims));
    const auto values = [&](std::size_t n, std::uint64_t seed) {
      if (!c.integers) return random_floats(n, -1.0f, 1.0f, seed);
      std::vector<float> v(n);
      for (float& x : v) x = static_cast<float>(random.uniform(0, 2));
      return v;
    };
    const std::vector<float> centres = values(static_cast<std::size_t>(c.words * c.dims), 5u);
    const std::vector<float> x = values(static_cast<std::size_t>(c.pixels * c.dims), 6u);
    const WordCentres codebook{c.words, c.dims, centres};
    const SoftAssignParams params{c.integers ? 1.5f : estimate_bandwidth(x, c.dims, codebook)};
    const SoftAssignment ref = soft_assign_ref(x, c.dims, codebook, params);
    for (const FastCpuKernel kernel : {FastCpuKernel::best, FastCpuKernel::baseline}) {
      const SoftAssignment fast = soft_assign_fast(x, c.dims, codebook, params, kernel);
      EXPECT_EQ(fast.pixels, ref.pixels);
      EXPECT_EQ(fast.words, ref.words) << c.words << " words, " << c.dims << " dims";
      EXPECT_EQ(fast.weights, ref.weights) << c.words << " words, " << c.dims << " dims";
    }
  }
}

TEST(SoftAssignFastCpu, RejectsWhatTheReferenceRejects) {
  const std::vector<float> few(4 * 2, 0.0f), x(10, 0.0f), enough(16 * 2, 0.0f);
  EXPECT_THROW(soft_assign_fast(x, 2, {4, 2, few}, {1.0f}), std::invalid_argument);
  EXPECT_THROW(soft_assign_fast(x, 3, {16, 2, enough}, {1.0f}), std::invalid_argument);
  EXPECT_THROW(soft_assign_fast(x, 2, {16, 2, enough}, {0.0f}), std::invalid_argument);
  std::vector<float> nan_x = x;
  nan_x[3] = NAN;
  EXPECT_THROW(soft_assign_fast(nan_x, 2, {16, 2, enough}, {1.0f}), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
