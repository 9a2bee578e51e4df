// The mean-field softmax's float exp (kernels_ref/exp_nonpositive.hpp) against exp in
// double, and the softmax itself (mean_field_update) against one taken in double.

#include "kernels_ref/exp_nonpositive.hpp"
#include "kernels_ref/mean_field.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <algorithm>
#include <vector>

namespace matchboost {
namespace {

// Error in units of the last place of the exact value's float binade.
double ulps(float got, double exact) {
  return std::abs(static_cast<double>(got) - exact) / std::ldexp(1.0, std::ilogb(exact) - 23);
}

TEST(ExpNonpositive, WithinOneAndAHalfUlpsFromZeroToTheFloor) {
  // Every 61st float of [-87, 0] (18 million of them; over all 1.1 billion the worst
  // is 1.22 ulps, near -59.95).
  double worst = 0.0;
  float worst_at = 0.0f;
  std::size_t checked = 0;
  for (std::uint32_t bits = 0;; bits += 61) {
    const float t = -std::bit_cast<float>(bits);
    if (t < kExpNonpositiveFloor) break;
    const double error = ulps(exp_nonpositive(t), std::exp(static_cast<double>(t)));
    if (error > worst) worst = error, worst_at = t;
    ++checked;
  }
  std::printf("%zu arguments: worst %.3f ulps at %.9g\n", checked, worst, static_cast<double>(worst_at));
  EXPECT_GT(checked, 18'000'000u);
  EXPECT_LE(worst, 1.5);
}

TEST(ExpNonpositive, ExactAtZeroAndZeroBelowTheFloor) {
  EXPECT_EQ(exp_nonpositive(0.0f), 1.0f);
  EXPECT_EQ(exp_nonpositive(-0.0f), 1.0f);
  EXPECT_GT(exp_nonpositive(kExpNonpositiveFloor), 0.0f);
  EXPECT_EQ(exp_nonpositive(std::nextafter(kExpNonpositiveFloor, -INFINITY)), 0.0f);
  EXPECT_EQ(exp_nonpositive(-1000.0f), 0.0f);
  EXPECT_EQ(exp_nonpositive(-INFINITY), 0.0f);
}

TEST(MeanFieldUpdate, FloatSoftmaxMatchesOneInDouble) {
  // 67 labels (not a multiple of the 8 reduction lanes), energies up to 24 in size, one
  // excluded label per pixel. Float rounds an energy by a relative 6e-8, which moves
  // exp(least - energy) by up to 6e-8 x 2 x 24 relative; the exp, the sum and the
  // division add a few ulps more: 4e-6 relative to each marginal bounds them all.
  constexpr int kLabels = 67, kPixels = 300;
  constexpr float kWeight = 8.0f;
  testing::Random random(7);
  const auto uniform = [&random](double lo, double hi) {
    return static_cast<float>(lo + (hi - lo) * static_cast<double>(random.uniform(0, 1 << 20)) / (1 << 20));
  };
  std::vector<float> unary(kPixels * kLabels), messages(unary.size()), q(unary.size(), 0.0f);
  for (std::size_t i = 0; i < unary.size(); ++i) {
    unary[i] = uniform(-16.0, 16.0);
    messages[i] = uniform(0.0, 1.0);
  }
  for (int p = 0; p < kPixels; ++p) unary[static_cast<std::size_t>(p * kLabels + p % kLabels)] = INFINITY;
  mean_field_update(unary, messages, kWeight, kLabels, q);

  double worst = 0.0;
  for (int p = 0; p < kPixels; ++p) {
    const std::size_t first = static_cast<std::size_t>(p) * kLabels;
    std::vector<double> energy(kLabels);
    double least = INFINITY, total = 0.0;
    for (std::size_t l = 0; l < kLabels; ++l) {
      energy[l] = static_cast<double>(unary[first + l]) - static_cast<double>(kWeight) * messages[first + l];
      least = std::min(least, energy[l]);
    }
    for (const double e : energy) total += std::exp(least - e);
    for (std::size_t l = 0; l < kLabels; ++l) {
      const double exact = std::exp(least - energy[l]) / total;
      if (exact == 0.0) {
        EXPECT_EQ(q[first + l], 0.0f) << "pixel " << p << " label " << l;
        continue;
      }
      worst = std::max(worst, std::abs(q[first + l] - exact) / exact);
    }
  }
  std::printf("float softmax against double: worst relative error %.3g\n", worst);
  EXPECT_LT(worst, 4e-6);
}

}  // namespace
}  // namespace matchboost
