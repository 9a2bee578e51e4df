// Flow's winner-take-all (host/pipeline/volume_decisions.hpp): the least-cost candidate, refined
// along each axis of flow_candidates' grid by a parabola (host/pipeline/sub_pixel.hpp); flow's
// inverse matching from the same volume.
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/sub_pixel.hpp"
#include "host/pipeline/volume_decisions.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <vector>

namespace matchboost {
namespace {

// One pixel's costs over the candidates: a separable quadratic bowl about (cx, cy).
std::vector<float> bowl(std::span<const CandidateOffset> candidates, float cx, float cy) {
  std::vector<float> cost;
  for (const CandidateOffset& c : candidates) {
    const float ex = static_cast<float>(c.dx) - cx, ey = static_cast<float>(c.dy) - cy;
    cost.push_back(ex * ex + 2.0f * ey * ey);
  }
  return cost;
}

TEST(FlowGridSide, RecognisesFlowCandidatesAndNothingElse) {
  EXPECT_EQ(flow_grid_side(flow_candidates(3, 1)), 7);
  EXPECT_EQ(flow_grid_side(flow_candidates(4, 2)), 5);
  EXPECT_EQ(flow_grid_side(flow_candidates(0, 1)), 1);
  std::vector<CandidateOffset> swapped = flow_candidates(1, 1);
  std::swap(swapped[0], swapped[1]);
  EXPECT_EQ(flow_grid_side(swapped), 0);
  std::vector<CandidateOffset> uneven = flow_candidates(1, 1);
  uneven[2].dx = 3;  // the first row's last vector two steps on
  EXPECT_EQ(flow_grid_side(uneven), 0);
  EXPECT_EQ(flow_grid_side(std::vector<CandidateOffset>{{0, 0}, {1, 0}}), 0);
}

TEST(FlowWinnerTakeAll, RefinesEachComponentToTheVertexOfAQuadraticCost) {
  // Stride 2: the winner (0, -2) is one candidate away from the true (0.7, -1.1) in y and
  // within a step in x; a parabola through three points of a quadratic is the quadratic.
  const std::vector<CandidateOffset> candidates = flow_candidates(4, 2);
  const cv::Mat flow = flow_winner_take_all(bowl(candidates, 0.7f, -1.1f), 1, 1, candidates);
  EXPECT_NEAR(flow.at<cv::Vec2f>(0, 0)[0], 0.7f, 1e-5f);
  EXPECT_NEAR(flow.at<cv::Vec2f>(0, 0)[1], -1.1f, 1e-5f);
}

TEST(FlowWinnerTakeAll, LeavesWhatItCannotRefineOnTheCandidate) {
  const std::vector<CandidateOffset> candidates = flow_candidates(1, 1);
  // Pixel 0: the winner (1, -1) is on the grid's edge in both axes. Pixel 1: the winner
  // (0, 0) has a NaN neighbour along x (refined along y only). Pixel 2: nothing valid.
  std::vector<float> cost = bowl(candidates, 1.4f, -1.3f);
  std::vector<float> second = bowl(candidates, 0.2f, 0.3f);
  second[3] = std::numeric_limits<float>::quiet_NaN();  // (-1, 0)
  cost.insert(cost.end(), second.begin(), second.end());
  cost.insert(cost.end(), candidates.size(), std::numeric_limits<float>::quiet_NaN());
  const cv::Mat flow = flow_winner_take_all(cost, 3, 1, candidates);
  EXPECT_EQ(flow.at<cv::Vec2f>(0, 0), cv::Vec2f(1.0f, -1.0f));
  EXPECT_EQ(flow.at<cv::Vec2f>(0, 1)[0], 0.0f);
  EXPECT_NEAR(flow.at<cv::Vec2f>(0, 1)[1], 0.3f, 1e-5f);
  EXPECT_TRUE(std::isnan(flow.at<cv::Vec2f>(0, 2)[0]) && std::isnan(flow.at<cv::Vec2f>(0, 2)[1]));

  // Candidates that are no grid: the winner as it is.
  const std::vector<CandidateOffset> line{{-1, 0}, {0, 0}, {2, 0}};
  const cv::Mat plain = flow_winner_take_all(std::vector<float>{1.0f, 0.2f, 0.9f}, 1, 1, line);
  EXPECT_EQ(plain.at<cv::Vec2f>(0, 0), cv::Vec2f(0.0f, 0.0f));
}

// An 8 x 5 volume over the 3 x 3 grid of flow_candidates(1, 1) whose every pixel moves by
// (1, 0): cost |dx - 1| + |dy|, NaN where x1 + c leaves the frame. Two pixels are made to
// prefer other vectors, at a cost (0.5) above the true matches' 0 so that the second
// frame's winners stay (1, 0): A at (3, 2) prefers (-1, -1), two columns off, and B at
// (5, 1) prefers (1, 1), one row off.
struct ShiftedVolume {
  static constexpr int kWidth = 8, kHeight = 5;
  std::vector<CandidateOffset> candidates = flow_candidates(1, 1);
  std::vector<float> cost;
  ShiftedVolume() {
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        for (const CandidateOffset& c : candidates) {
          const bool inside = x + c.dx >= 0 && x + c.dx < kWidth && y + c.dy >= 0 && y + c.dy < kHeight;
          float value = static_cast<float>(std::abs(c.dx - 1) + std::abs(c.dy));
          if ((x == 3 && y == 2) || (x == 5 && y == 1)) {
            const CandidateOffset preferred = x == 3 ? CandidateOffset{-1, -1} : CandidateOffset{1, 1};
            value = c.dx == preferred.dx && c.dy == preferred.dy ? 0.5f : 3.0f;
          }
          cost.push_back(inside ? value : std::numeric_limits<float>::quiet_NaN());
        }
  }
};

TEST(FlowInverseMatch, PassesConsistentPixelsWithinTheToleranceInGridSteps) {
  const ShiftedVolume v;
  const cv::Mat loose = flow_inverse_match_valid(v.cost, v.kWidth, v.kHeight, v.candidates, 1);
  const cv::Mat strict = flow_inverse_match_valid(v.cost, v.kWidth, v.kHeight, v.candidates, 0);
  ASSERT_EQ(loose.type(), CV_8UC1);
  ASSERT_EQ(loose.size(), cv::Size(v.kWidth, v.kHeight));
  for (int y = 0; y < v.kHeight; ++y)
    for (int x = 0; x < v.kWidth; ++x) {
      const bool a = x == 3 && y == 2, b = x == 5 && y == 1;
      // The last column cannot move by (1, 0); its winner (0, 0) is one step from the
      // second frame's (1, 0) there.
      const bool off_by_a_step = b || x == v.kWidth - 1;
      EXPECT_EQ(loose.at<std::uint8_t>(y, x), a ? 0 : 255) << x << "," << y;
      EXPECT_EQ(strict.at<std::uint8_t>(y, x), a || off_by_a_step ? 0 : 255) << x << "," << y;
    }
}

TEST(FlowInverseMatch, RejectsAVolumeOfAnotherSizeAndCandidatesThatAreNoGrid) {
  const ShiftedVolume v;
  EXPECT_THROW(flow_inverse_match_valid(v.cost, v.kWidth - 1, v.kHeight, v.candidates), std::invalid_argument);
  std::vector<CandidateOffset> swapped = v.candidates;
  std::swap(swapped[0], swapped[1]);
  EXPECT_THROW(flow_inverse_match_valid(v.cost, v.kWidth, v.kHeight, swapped), std::invalid_argument);
}

TEST(ParabolaVertexOffset, IsTheVertexWithinHalfAStepOrNothing) {
  EXPECT_FLOAT_EQ(parabola_vertex_offset(1.0f, 0.0f, 1.0f), 0.0f);
  EXPECT_FLOAT_EQ(parabola_vertex_offset(0.0f, 0.0f, 2.0f), -0.5f);   // (x + 0.5)² + c through the three
  EXPECT_FLOAT_EQ(parabola_vertex_offset(3.0f, 1.0f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(parabola_vertex_offset(1.0f, 2.0f, 1.0f), 0.0f);    // concave
  EXPECT_FLOAT_EQ(parabola_vertex_offset(std::numeric_limits<float>::infinity(), 0.0f, 1.0f), 0.0f);
}

}  // namespace
}  // namespace matchboost
