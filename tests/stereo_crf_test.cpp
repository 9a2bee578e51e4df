// The stereo CRF (host/crf/stereo_crf.hpp): its unary energies, and the CRF on a real
// pair, Middlebury tsukuba from ../shared/data with a plain absolute-difference unary (no
// trained model needed).

#include "host/crf/stereo_crf.hpp"
#include "host/pipeline/disparity.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace matchboost {
namespace {

TEST(CrfUnary, DoublesTheCostExcludesOffImageCandidatesAndZeroesEveryCandidateOfMaskedPixels) {
  const std::vector<float> cost = {1.0f, NAN, 3.0f, NAN, INFINITY, -1.0f};  // 3 pixels x 2 labels
  const std::vector<float> every = unary_from_cost(cost, 2);
  const std::vector<float> expected_every = {2.0f, INFINITY, 6.0f, INFINITY, INFINITY, -2.0f};
  EXPECT_EQ(every, expected_every);

  // The masked pixel's off-image candidate is no longer excluded: without its unary the
  // pixel may take a disparity whose match lies outside the right image.
  const cv::Mat keep = (cv::Mat_<std::uint8_t>(1, 3) << 1, 0, 255);
  const std::vector<float> masked = unary_from_cost(cost, 2, keep);
  const std::vector<float> expected_masked = {2.0f, INFINITY, 0.0f, 0.0f, INFINITY, -2.0f};
  EXPECT_EQ(masked, expected_masked);

  EXPECT_THROW(unary_from_cost(cost, 4), std::invalid_argument);
  EXPECT_THROW(unary_from_cost(cost, 2, cv::Mat::ones(1, 2, CV_8UC1)), std::invalid_argument);

  // stereo_unary takes a mask that is a view into a larger image as well.
  const cv::Mat padded = (cv::Mat_<std::uint8_t>(2, 4) << 9, 1, 0, 255, 9, 9, 9, 9);
  const StereoVolume volume{3, 1, 2, 0, cost};
  EXPECT_EQ(stereo_unary(volume, padded(cv::Rect(1, 0, 3, 1))), expected_masked);
}

// A fronto-parallel scene at disparity 6 in one colour: the pixels left of x = 5 see their
// match outside the right image, fail inverse matching and, without unary, take the
// disparity 6 of the surface around them, a candidate their own costs excluded.
TEST(StereoCrf, PixelsWhoseMatchLeftTheRightViewTakeTheirSurfacesDisparity) {
  constexpr int kWidth = 24, kHeight = 8, kLabels = 8, kTrue = 6;
  std::vector<float> cost;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      for (int d = 0; d < kLabels; ++d) cost.push_back(x - d < 0 ? NAN : 0.5f * static_cast<float>(std::abs(d - kTrue)) - 1.0f);
  const StereoVolume volume{kWidth, kHeight, kLabels, 0, cost};
  const cv::Mat valid = inverse_match_valid(volume);
  const cv::Mat left(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 140, 200));
  CrfParams params;
  params.planarity = false;
  const cv::Mat disparity = regularise_stereo(volume, left, valid, params).disparity;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      if (x < kTrue - 1) {
        EXPECT_EQ(valid.at<std::uint8_t>(y, x), 0) << x;  // its winner x lands on a right pixel whose winner is 6
        EXPECT_NEAR(disparity.at<float>(y, x), kTrue, 0.5f) << x << "," << y;
      } else if (x >= kTrue) {
        EXPECT_NEAR(disparity.at<float>(y, x), kTrue, 0.5f) << x << "," << y;
      }
    }
}

constexpr const char* kTsukuba = "/work/shared/data/stereo/eval/middlebury_v2/tsukuba";

// At half resolution (truth = value / 32): the fraction of non-occluded ground-truth
// pixels off by more than 1 half-resolution pixel, i.e. bad-2 at full resolution.
double bad2(const cv::Mat& disparity, const cv::Mat& truth, const cv::Mat& nonocc) {
  int bad = 0, counted = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (nonocc.at<std::uint8_t>(y, x) != 255 || truth.at<std::uint8_t>(y, x) == 0) continue;
      ++counted;
      const float d = disparity.at<float>(y, x), t = truth.at<std::uint8_t>(y, x) / 32.0f;
      bad += !(std::abs(d - t) <= 1.0f);
    }
  return static_cast<double>(bad) / counted;
}

// Tsukuba at half resolution (192 x 144, disparities 0..7: about a second per CRF) with a
// weak unary: the sum of absolute B, G, R differences over a 3x3 window, / 64.
class StereoCrfTsukuba : public ::testing::Test {
 protected:
  static constexpr int labels = 8;

  void SetUp() override {
    const std::filesystem::path dir(kTsukuba);
    if (!std::filesystem::exists(dir / "imL.png")) GTEST_SKIP() << kTsukuba << " is absent (see ../shared/data/README.md)";
    const auto half = [](const cv::Mat& image, int interpolation) {
      cv::Mat out;
      cv::resize(image, out, cv::Size(image.cols / 2, image.rows / 2), 0, 0, interpolation);
      return out;
    };
    left = half(cv::imread((dir / "imL.png").string(), cv::IMREAD_COLOR), cv::INTER_AREA);
    right = half(cv::imread((dir / "imR.png").string(), cv::IMREAD_COLOR), cv::INTER_AREA);
    truth = half(cv::imread((dir / "groundtruth.png").string(), cv::IMREAD_GRAYSCALE), cv::INTER_NEAREST);
    nonocc = half(cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE), cv::INTER_NEAREST);
    cv::Mat left_f, right_f;
    left.convertTo(left_f, CV_32FC3);
    right.convertTo(right_f, CV_32FC3);
    cost.assign(left.total() * labels, NAN);
    for (int d = 0; d < labels; ++d) {
      cv::Mat shifted(right_f.size(), CV_32FC3, cv::Scalar::all(0)), difference, summed;
      right_f(cv::Rect(0, 0, right.cols - d, right.rows)).copyTo(shifted(cv::Rect(d, 0, right.cols - d, right.rows)));
      cv::absdiff(left_f, shifted, difference);
      cv::blur(difference, summed, cv::Size(3, 3));
      for (int y = 0; y < left.rows; ++y)
        for (int x = d; x < left.cols; ++x) {
          const cv::Vec3f v = summed.at<cv::Vec3f>(y, x);
          cost[(static_cast<std::size_t>(y * left.cols + x)) * labels + static_cast<std::size_t>(d)] = (v[0] + v[1] + v[2]) / 64.0f;
        }
    }
  }

  StereoVolume volume() const { return {left.cols, left.rows, labels, 0, cost}; }

  cv::Mat left, right, truth, nonocc;
  std::vector<float> cost;
};

TEST_F(StereoCrfTsukuba, RegularisesARealPairAndConverges) {
  const StereoVolume volume = this->volume();
  const cv::Mat unary_disparity = winner_take_all(volume), valid = inverse_match_valid(volume);
  CrfParams params;
  params.sigma_loc = 5.0f;  // the default 10 px at full resolution
  params.iterations = 5;
  params.convergence = 0.0f;
  const StereoCrfResult crf = regularise_stereo(volume, left, valid, params);
  params.planarity = false;
  const StereoCrfResult flat = regularise_stereo(volume, left, valid, params);
  const double unary_bad = bad2(unary_disparity, truth, nonocc), crf_bad = bad2(crf.disparity, truth, nonocc);
  const double flat_bad = bad2(flat.disparity, truth, nonocc);
  const std::vector<float>& changes = crf.mean_field.changes;
  std::printf("tsukuba / 2, 3x3 SAD unary, bad-2 (full-res px): unary %.1f%%, CRF %.1f%%, CRF + planarity %.1f%%; "
              "largest marginal change per iteration %.3f .. %.3f\n",
              100 * unary_bad, 100 * flat_bad, 100 * crf_bad, changes.front(), changes.back());
  EXPECT_LT(flat_bad, 0.8 * unary_bad);
  EXPECT_LT(crf_bad, 0.8 * unary_bad);
  EXPECT_LT(changes.back(), changes.front());
}

TEST_F(StereoCrfTsukuba, TheRightViewsCrfConfirmsMostPixelsAndRejectsMostlyWrongOnes) {
  const StereoVolume volume = this->volume();
  CrfParams params;
  params.sigma_loc = 5.0f;
  params.planarity = false;
  const cv::Mat left_crf = regularise_stereo(volume, left, inverse_match_valid(volume), params).disparity;
  const cv::Mat right_crf = regularise_stereo_right_view(volume, right, params);
  ASSERT_EQ(right_crf.size(), left.size());
  const cv::Mat checked = consistent_disparity(left_crf, right_crf);
  // Over the non-occluded pixels with truth: how many the check keeps, and the bad-2
  // rate of those it keeps and of those it removes.
  int kept = 0, kept_bad = 0, removed = 0, removed_bad = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (nonocc.at<std::uint8_t>(y, x) != 255 || truth.at<std::uint8_t>(y, x) == 0) continue;
      const bool bad = !(std::abs(left_crf.at<float>(y, x) - truth.at<std::uint8_t>(y, x) / 32.0f) <= 1.0f);
      if (std::isfinite(checked.at<float>(y, x))) {
        ++kept;
        kept_bad += bad;
      } else {
        ++removed;
        removed_bad += bad;
      }
    }
  std::printf("left-right check of the CRF: %d of %d pixels kept, bad-2 %.1f%% of the kept, %.1f%% of the removed\n", kept,
              kept + removed, 100.0 * kept_bad / kept, removed ? 100.0 * removed_bad / removed : 0.0);
  EXPECT_GT(kept, 0.8 * (kept + removed));
  ASSERT_GT(removed, 0);
  EXPECT_GT(static_cast<double>(removed_bad) / removed, 3.0 * kept_bad / kept);
}

}  // namespace
}  // namespace matchboost
