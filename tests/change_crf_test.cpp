#include "host/crf/change_crf.hpp"
#include "host/crf/marginal_agreement.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace matchboost {
namespace {

// A grey image with a bright square that changed (P 0.8), and specks of P 0.6 on the
// unchanged ground (P 0.2 around them).
struct ChangeScene {
  cv::Mat image{48, 40, CV_8UC3, cv::Scalar(90, 90, 90)};
  cv::Mat probability{48, 40, CV_32FC1, cv::Scalar(0.2f)};
  ChangeScene() {
    image(cv::Rect(20, 20, 14, 14)).setTo(cv::Scalar(220, 220, 220));
    probability(cv::Rect(20, 20, 14, 14)).setTo(0.8f);
    for (const cv::Point speck : {cv::Point(5, 5), cv::Point(10, 30), cv::Point(30, 8)}) probability.at<float>(speck) = 0.6f;
  }
};

TEST(ChangeCrf, RemovesSpecksAndKeepsTheChangedSurface) {
  const ChangeScene s;
  const ChangeCrfResult r = regularise_change(s.probability, s.image, change_crf_defaults());
  ASSERT_EQ(r.change.type(), CV_32FC1);
  ASSERT_EQ(r.change.size(), s.image.size());
  ASSERT_EQ(r.mean_field.q.size(), s.image.total() * 2);
  for (std::size_t p = 0; p < s.image.total(); ++p)
    ASSERT_NEAR(r.mean_field.q[2 * p] + r.mean_field.q[2 * p + 1], 1.0f, 1e-5f) << p;
  for (const cv::Point speck : {cv::Point(5, 5), cv::Point(10, 30), cv::Point(30, 8)})
    EXPECT_LT(r.change.at<float>(speck), 0.5f) << speck;
  EXPECT_GT(r.change.at<float>(26, 26), 0.8f);  // the square's centre: more sure than the unary
  EXPECT_LT(r.change.at<float>(40, 5), 0.2f);   // the ground: likewise
}

TEST(ChangeCrf, BadInputIsRefused) {
  const ChangeScene s;
  EXPECT_THROW(regularise_change(s.probability(cv::Rect(0, 0, 39, 48)).clone(), s.image, change_crf_defaults()),
               std::invalid_argument);
  cv::Mat as_double;
  s.probability.convertTo(as_double, CV_64FC1);
  EXPECT_THROW(regularise_change(as_double, s.image, change_crf_defaults()), std::invalid_argument);
  CrfParams planes = change_crf_defaults();
  planes.planarity = true;
  EXPECT_THROW(regularise_change(s.probability, s.image, planes), std::invalid_argument);
}

class ChangeCrfDevice : public testing::VulkanTest {};

// The device's two-label mean field against the reference, within the bounds of the
// flat mean field (host/crf/marginal_agreement.hpp).
TEST_F(ChangeCrfDevice, MatchesTheReference) {
  const ChangeScene s;
  const ChangeCrfResult expected = regularise_change(s.probability, s.image, change_crf_defaults());
  const ChangeCrfResult actual = regularise_change(s.probability, s.image, change_crf_defaults(), &testing::vulkan());
  const MarginalAgreement a =
      compare_marginals(expected.mean_field.q, actual.mean_field.q, 2, kMarginalTieGap, kMarginalPixelBound);
  EXPECT_LT(a.max_abs, kMarginalPixelBound) << a.describe();
  EXPECT_EQ(a.argmax_differ_not_tie, 0u) << a.describe();
}

}  // namespace
}  // namespace matchboost
