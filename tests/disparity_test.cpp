// The volume's right view, the left-right check of two disparity maps and the one read
// from a single volume (host/pipeline/disparity.hpp), on a scene whose occlusions are
// known exactly and against their definitions.

#include "host/pipeline/disparity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace matchboost {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// The index of candidate d of pixel (x, y) in a volume `width` wide with `disparities` candidates.
std::size_t cell(int x, int y, int d, int width, int disparities) { return (u(y) * u(width) + u(x)) * u(disparities) + u(d); }

// One row, repeated: a background at disparity 2 and, over left pixels [15, 25), a
// foreground at 6. The right row is random; the left row copies it where the right
// image sees it, left(x) = right(x - d(x)), so the true match of every visible pixel
// costs exactly 0 and every other candidate more (the values are distinct).
// Cost = |left(x) - right(x - d)|.
struct OccludingScene {
  static constexpr int kWidth = 40, kHeight = 3, kDisparities = 9;
  static constexpr int kForegroundBegin = 15, kForegroundEnd = 25, kForeground = 6, kBackground = 2;

  static int left_truth(int x) { return x >= kForegroundBegin && x < kForegroundEnd ? kForeground : kBackground; }

  OccludingScene() {
    // Right pixel xr is seen by the left pixel x with x - d(x) = xr; the foreground wins.
    right_truth.assign(kWidth, -1);
    for (int x = 0; x < kWidth; ++x)
      if (const int xr = x - left_truth(x); xr >= 0 && left_truth(x) > right_truth[u(xr)]) right_truth[u(xr)] = left_truth(x);
    std::mt19937 random(7);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    std::vector<float> right(kWidth), left(kWidth);
    for (float& v : right) v = value(random);
    // An occluded left pixel shows what the right image does not: a value of its own.
    for (int x = 0; x < kWidth; ++x) left[u(x)] = left_visible(x) ? right[u(x - left_truth(x))] : value(random);
    cost.assign(u(kWidth * kHeight * kDisparities), NAN);
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        for (int d = 0; d <= x && d < kDisparities; ++d)
          cost[cell(x, y, d, kWidth, kDisparities)] = std::abs(left[u(x)] - right[u(x - d)]);
  }

  // A left pixel is visible in the right image when the right pixel it lands on sees it.
  bool left_visible(int x) const {
    const int xr = x - left_truth(x);
    return xr >= 0 && right_truth[u(xr)] == left_truth(x);
  }

  StereoVolume volume() const { return {kWidth, kHeight, kDisparities, 0, cost}; }

  std::vector<float> cost;
  std::vector<int> right_truth;  // per right pixel: its disparity, -1 where no left pixel sees it
};

TEST(MirroredRightView, ReadsEachRightPixelsCandidatesMirroredAndIsItsOwnInverse) {
  const OccludingScene scene;
  const StereoVolume volume = scene.volume();
  const std::vector<float> mirrored = mirrored_right_view(volume);
  ASSERT_EQ(mirrored.size(), scene.cost.size());
  const int w = OccludingScene::kWidth;
  for (int y = 0; y < OccludingScene::kHeight; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < OccludingScene::kDisparities; ++d) {
        const float m = mirrored[cell(x, y, d, w, OccludingScene::kDisparities)];
        // Mirrored pixel x is right pixel w - 1 - x; its candidate d is left pixel w - 1 - x + d.
        const int left_x = w - 1 - x + d;
        if (left_x >= w) EXPECT_TRUE(std::isnan(m)) << x << ", " << d;
        else EXPECT_EQ(m, volume.at(left_x, y, d)) << x << ", " << d;
        EXPECT_EQ(std::isnan(m), x - d < 0) << "NaN exactly where x' - d leaves the image, as in a left volume";
      }
  // Mirroring the mirrored volume gives back the original.
  const std::vector<float> twice = mirrored_right_view({w, OccludingScene::kHeight, OccludingScene::kDisparities, 0, mirrored});
  for (std::size_t i = 0; i < twice.size(); ++i) {
    if (std::isnan(scene.cost[i])) EXPECT_TRUE(std::isnan(twice[i])) << i;
    else EXPECT_EQ(twice[i], scene.cost[i]) << i;
  }
}

TEST(MirroredRightView, ItsWinnersAreTheRightViewsDisparities) {
  const OccludingScene scene;
  const std::vector<float> mirrored = mirrored_right_view(scene.volume());
  const cv::Mat winners = winner_take_all({OccludingScene::kWidth, OccludingScene::kHeight, OccludingScene::kDisparities, 0, mirrored});
  int checked = 0;
  for (int y = 0; y < OccludingScene::kHeight; ++y)
    for (int xr = 0; xr < OccludingScene::kWidth; ++xr) {
      if (scene.right_truth[u(xr)] < 0) continue;
      // The sub-pixel refinement moves a winner by less than half a disparity.
      EXPECT_NEAR(winners.at<float>(y, OccludingScene::kWidth - 1 - xr), scene.right_truth[u(xr)], 0.5f) << xr;
      ++checked;
    }
  EXPECT_GT(checked, OccludingScene::kHeight * OccludingScene::kWidth * 3 / 4);
}

// inverse_match_valid against its definition, visited per right pixel: costs from a few
// values (many ties, which go to the smaller disparity on both sides), NaNs, a negative
// d_min, more disparities than the row is wide; the float and the aggregated volume alike.
TEST(InverseMatchValid, EqualsItsDefinitionWithTiesAndMissingCosts) {
  std::mt19937 random(5);
  for (const auto& [width, height, disparities, d_min] : {std::tuple{23, 4, 7, 0}, std::tuple{11, 3, 14, -3},
                                                          std::tuple{1, 2, 3, -1}}) {
    std::vector<float> cost(u(width) * u(height) * u(disparities));
    std::vector<std::uint16_t> integers(cost.size());
    for (std::size_t i = 0; i < cost.size(); ++i) {
      integers[i] = static_cast<std::uint16_t>(random() % 4);
      cost[i] = random() % 9 == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(integers[i]);
    }
    const StereoVolume volume{width, height, disparities, d_min, cost};
    const AggregatedVolume aggregated{width, height, disparities, d_min, integers};
    const auto expected = [&](const auto& v, int tolerance) {
      cv::Mat valid(height, width, CV_8UC1, cv::Scalar(0));
      // The least cost of pixel (x, y)'s candidates (left view), or of right pixel x's,
      // which lie at (x + d_min + k, y, k).
      const auto winner = [&](int x, int y, bool right_view) {
        int best = -1;
        float best_cost = 0.0f;
        for (int k = 0; k < disparities; ++k) {
          const int xl = right_view ? x + d_min + k : x;
          if (xl < 0 || xl >= width) continue;
          const float c = v.at(xl, y, k);
          if (std::isfinite(c) && (best < 0 || c < best_cost)) best = k, best_cost = c;
        }
        return best;
      };
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
          const int k = winner(x, y, false);
          const int xr = x - d_min - k;
          if (k < 0 || xr < 0 || xr >= width) continue;
          const int back = winner(xr, y, true);
          if (back >= 0 && std::abs(back - k) <= tolerance) valid.at<std::uint8_t>(y, x) = 255;
        }
      return valid;
    };
    for (int tolerance : {0, 1}) {
      EXPECT_EQ(cv::countNonZero(inverse_match_valid(volume, tolerance) != expected(volume, tolerance)), 0);
      EXPECT_EQ(cv::countNonZero(inverse_match_valid(aggregated, tolerance) != expected(aggregated, tolerance)), 0);
    }
  }
}

TEST(ConsistentDisparity, KeepsTheVisiblePixelsAndRemovesTheOccludedOnes) {
  const OccludingScene scene;
  const StereoVolume volume = scene.volume();
  const std::vector<float> mirrored = mirrored_right_view(volume);
  cv::Mat right;
  cv::flip(winner_take_all({volume.width, volume.height, volume.disparities, 0, mirrored}), right, 1);
  cv::Mat left = winner_take_all(volume);
  // Whole disparities, so that a tolerance of half a disparity asks for exact agreement.
  for (cv::Mat* map : {&left, &right})
    map->forEach<float>([](float& d, const int*) { d = std::isfinite(d) ? std::round(d) : d; });
  const cv::Mat checked = consistent_disparity(left, right, 0.5f);
  int occluded = 0;
  for (int y = 0; y < volume.height; ++y)
    for (int x = 0; x < volume.width; ++x) {
      const float d = checked.at<float>(y, x);
      if (scene.left_visible(x)) {
        EXPECT_EQ(d, OccludingScene::left_truth(x)) << x;
      } else {
        EXPECT_TRUE(std::isnan(d)) << x << ": occluded (or its match outside the right image), kept as " << d;
        ++occluded;
      }
    }
  EXPECT_EQ(occluded, volume.height * (4 + OccludingScene::kBackground));  // [11, 15) and the two border pixels
}

TEST(ConsistentDisparity, AppliesTheToleranceAndRejectsWhatCannotBeChecked) {
  cv::Mat left(1, 6, CV_32FC1, cv::Scalar(2.0f)), right(1, 6, CV_32FC1, cv::Scalar(2.0f));
  right.at<float>(0, 1) = 3.0f;   // left x = 3 lands here: 1 px off
  right.at<float>(0, 2) = 3.5f;   // left x = 4: 1.5 px off
  right.at<float>(0, 3) = NAN;    // left x = 5: nothing to check against
  left.at<float>(0, 0) = NAN;
  const cv::Mat checked = consistent_disparity(left, right, 1.0f);
  EXPECT_TRUE(std::isnan(checked.at<float>(0, 0)));  // not finite on the left
  EXPECT_TRUE(std::isnan(checked.at<float>(0, 1)));  // x - 2 leaves the image
  EXPECT_EQ(checked.at<float>(0, 2), 2.0f);
  EXPECT_EQ(checked.at<float>(0, 3), 2.0f);
  EXPECT_TRUE(std::isnan(checked.at<float>(0, 4)));
  EXPECT_TRUE(std::isnan(checked.at<float>(0, 5)));
  EXPECT_THROW(consistent_disparity(left, cv::Mat(1, 5, CV_32FC1), 1.0f), std::invalid_argument);
  EXPECT_THROW(consistent_disparity(left, cv::Mat(1, 6, CV_8UC1), 1.0f), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
