// Hard-negative mining for stereo training: what is mined (the best-scoring wrong
// disparities, checked against the reference cost volume), the reweighting that carries
// boosting over to the larger set, and a mining run that resumes exactly.
#include "host/classifier.hpp"
#include "host/matcher.hpp"
#include "host/model/random_model.hpp"
#include "host/training/hard_negatives.hpp"
#include "host/training/trainer.hpp"
#include "temp_folder.hpp"
#include "training_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace matchboost {
namespace {

using testing::shifted_pair;
using testing::TinyTraining;

TEST(HardNegatives, AreTheBestScoringWrongDisparitiesOfTheReferenceCostVolume) {
  TinyTraining t;
  t.config.boost.rounds = 12;
  const model::Model model = training::train_matching_model(t.pairs, t.codebooks, t.config).model;
  // Wider disparities than the training's, so that every pixel has many wrong ones.
  const std::vector<datasets::GroundTruthPair> pairs{shifted_pair(64, 32, 10, 51), shifted_pair(64, 32, 14, 52)};
  training::SamplingParams sampling = t.config.sampling;
  sampling.positives_per_pair = 60;
  const training::TrainingSet set(pairs, datasets::Task::stereo, stack_config_for(model), sampling);
  const int per_positive = 2;
  const std::vector<training::MatchSample> mined =
      training::mine_stereo_negatives(set, pairs, model, sampling.margin, per_positive);
  ASSERT_EQ(mined.size(), set.positives() * per_positive);

  // Mined disparities per positive pixel.
  std::map<std::tuple<std::uint32_t, int, int>, std::vector<int>> by_pixel;
  for (const training::MatchSample& s : mined) {
    EXPECT_EQ(s.label, -1);
    EXPECT_EQ(s.y1, s.y2);
    const int d = s.x1 - s.x2, truth = s.pair == 0 ? 10 : 14;
    EXPECT_GE(s.x2, 0);
    EXPECT_GT(std::abs(d - truth), sampling.margin) << "a mined negative within the margin";
    EXPECT_LE(d, truth) << "beyond the pair's d_max";
    by_pixel[{s.pair, s.x1, s.y1}].push_back(d);
  }
  for (const training::MatchSample& s : set.samples())
    if (s.label > 0) {
      EXPECT_EQ(by_pixel[std::make_tuple(s.pair, s.x1, s.y1)].size(), 2u) << "positive at " << s.x1 << "," << s.y1;
    }

  // Each pixel's mined disparities cost no more than any admissible one left out.
  const Matcher reference(model, {ComputePath::reference, "", false});
  for (std::uint32_t p = 0; p < pairs.size(); ++p) {
    const int range = p == 0 ? 10 : 14, candidates = range + 1, width = pairs[p].first.cols;
    const std::vector<float> cost = reference.cost_volume(pairs[p].first, pairs[p].second, stereo_candidates(0, range));
    for (const auto& [pixel, ds] : by_pixel) {
      const auto [pair, x, y] = pixel;
      if (pair != p) continue;
      const float* c = cost.data() + static_cast<std::size_t>((y * width + x) * candidates);
      const float worst_mined = std::max(c[ds[0]], c[ds[1]]);
      for (int d = 0; d <= std::min(range, x); ++d) {
        if (std::abs(d - range) <= sampling.margin || d == ds[0] || d == ds[1]) continue;
        EXPECT_LE(worst_mined, c[d]) << "pair " << p << " pixel " << x << "," << y << ": d " << d << " scores higher";
      }
    }
  }
}

TEST(HardNegatives, ReweightingFromTheResponsesReproducesBoostingsOwnWeights) {
  TinyTraining t;
  model::RandomModelParams rect_params = t.config.rectangles;
  rect_params.stumps = 0;
  const model::Model skeleton = model::random_model(t.codebooks, rect_params);
  const training::TrainingSet set(t.pairs, datasets::Task::stereo, stack_config_for(skeleton), t.config.sampling);
  std::array<std::uint32_t, kRepresentations> channels{};
  for (int r = 0; r < kRepresentations; ++r)
    channels[static_cast<std::size_t>(r)] = model::channel_count(skeleton, static_cast<Representation>(r));
  training::BoostParams params = t.config.boost;
  params.rounds = 10;
  training::BoostState state = training::initial_state(set);
  training::boost(set, skeleton.rectangles, channels, params, state);

  training::BoostState again = state;
  training::reweight(set, set.responses(skeleton.rectangles, state.stumps), again);
  ASSERT_EQ(again.weights.size(), state.weights.size());
  for (std::size_t i = 0; i < state.weights.size(); ++i)
    EXPECT_NEAR(again.weights[i], state.weights[i], 1e-12 + 1e-9 * state.weights[i]) << "sample " << i;
  EXPECT_NEAR(again.log_loss, state.log_loss, 1e-9);
  EXPECT_EQ(again.losses, state.losses);
}

TEST(HardNegatives, AMiningRunGrowsTheNegativesAndResumesExactly) {
  TinyTraining t;
  t.config.boost.rounds = 12;
  t.config.hard_negatives.rounds = {4, 8};
  const training::TrainRun whole = training::train_matching_model(t.pairs, t.codebooks, t.config);
  // Every positive's pixel has a wrong disparity (d = 0 at least), one per mining.
  EXPECT_EQ(whole.negatives, 8 * whole.positives + 2 * whole.positives);
  ASSERT_EQ(whole.losses.size(), 13u);
  // Within a segment the loss never rises (see Boosting.LossStartsAtOneAndNeverRises);
  // the first round after a mining is measured on the larger set.
  for (const std::size_t m : {1u, 2u, 3u, 4u, 6u, 7u, 8u, 10u, 11u, 12u})
    EXPECT_LE(whole.losses[m], whole.losses[m - 1] * (1.0 + 1e-6)) << "round " << m;

  training::TrainConfig plain = t.config;
  plain.hard_negatives.rounds.clear();
  EXPECT_NE(model::encode_model(training::train_matching_model(t.pairs, t.codebooks, plain).model),
            model::encode_model(whole.model))
      << "mining changed nothing";

  // Stopped exactly at a mining round and between two, then resumed.
  for (const int stop_at : {4, 6}) {
    testing::TempFolder folder("matchboost-hard-negatives");
    const std::string checkpoint = folder.file("train.ckpt");
    int rounds_seen = 0;
    const training::TrainRun partial = training::train_matching_model(
        t.pairs, t.codebooks, t.config, checkpoint, 100, {}, [&] { return ++rounds_seen == stop_at; });
    ASSERT_EQ(partial.model.stumps.size(), static_cast<std::size_t>(stop_at));
    const training::TrainRun resumed = training::train_matching_model(t.pairs, t.codebooks, t.config, checkpoint, 100);
    EXPECT_TRUE(resumed.resumed);
    EXPECT_EQ(model::encode_model(resumed.model), model::encode_model(whole.model)) << "stopped at " << stop_at;
    EXPECT_EQ(resumed.losses, whole.losses) << "stopped at " << stop_at;
    EXPECT_EQ(resumed.negatives, whole.negatives);
  }
}

TEST(HardNegatives, BadSchedulesAndOtherTasksAreRejected) {
  TinyTraining t;
  t.config.hard_negatives.rounds = {8, 4};
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, t.config), std::invalid_argument);
  t.config.hard_negatives.rounds = {0};
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, t.config), std::invalid_argument);
  t.config.hard_negatives.rounds = {4};
  t.config.task = datasets::Task::flow;
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, t.config), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
