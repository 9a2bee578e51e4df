// The boosted trainer: GentleBoost's stump fit on 1-D data, loss behaviour, determinism,
// resuming from a checkpoint, and a tiny end-to-end stereo training that must beat a
// random model on held-out synthetic pairs.
#include "host/io/atomic_file.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/training/checkpoint.hpp"
#include "host/training/match_samples.hpp"
#include "host/training/stump_fit.hpp"
#include "host/training/trainer.hpp"
#include "temp_folder.hpp"
#include "training_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace matchboost {
namespace {

using testing::shifted_pair;
using testing::TinyTraining;
using training::fit_stump;

TEST(StumpFit, FindsTheSeparatingThresholdOfOneDimensionalData) {
  codebook::SplitMix64 rng(5);
  std::vector<float> values;
  std::vector<std::int8_t> labels;
  for (int i = 0; i < 4000; ++i) {
    const float v = static_cast<float>(rng.unit());
    values.push_back(v);
    labels.push_back(v > 0.3f ? 1 : -1);
  }
  const std::vector<double> weights(values.size(), 1.0 / static_cast<double>(values.size()));
  const training::StumpFit fit = fit_stump(values, labels, weights, 256);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.theta, 0.3f, 0.01f);
  EXPECT_NEAR(fit.below, -1.0, 0.02);  // weighted label means of the two sides
  EXPECT_NEAR(fit.above, 1.0, 0.02);
}

TEST(StumpFit, SidesAreWeightedLabelMeans) {
  // Values 0..3, labels and weights chosen by hand; the best split is between 1 and 2.
  const std::vector<float> values{0, 1, 2, 3, training::kAlwaysBelow};
  const std::vector<std::int8_t> labels{-1, -1, 1, 1, 1};
  const std::vector<double> weights{0.3, 0.2, 0.2, 0.2, 0.1};
  const training::StumpFit fit = fit_stump(values, labels, weights);
  ASSERT_TRUE(fit.valid);
  EXPECT_GT(fit.theta, 1.0f);
  EXPECT_LT(fit.theta, 2.0f);
  EXPECT_DOUBLE_EQ(fit.below, (-0.3 - 0.2 + 0.1) / 0.6);  // the empty-window sample is below every threshold
  EXPECT_DOUBLE_EQ(fit.above, 1.0);
}

TEST(StumpFit, SidesMatchADirectSumOverTiedRandomValues) {
  // Few distinct values (many ties, each a possible threshold neighbour) in random order,
  // some empty windows, uneven weights; for every threshold count the fit's two sides
  // must be the weighted label means of exactly the values at or below / above theta.
  for (const int thresholds : {1, 3, 7, 8, 64, 100}) {
    codebook::SplitMix64 rng(static_cast<std::uint64_t>(thresholds));
    std::vector<float> values;
    std::vector<std::int8_t> labels;
    std::vector<double> weights;
    for (int i = 0; i < 3000; ++i) {
      const int level = static_cast<int>(rng.below(90));
      values.push_back(level == 0 ? training::kAlwaysBelow : static_cast<float>(level) * 0.25f - 5.0f);
      labels.push_back(rng.unit() < 0.2 + 0.6 * level / 90.0 ? 1 : -1);
      weights.push_back(0.5 + rng.unit());
    }
    const training::StumpFit fit = fit_stump(values, labels, weights, thresholds);
    ASSERT_TRUE(fit.valid) << thresholds;
    double low_w = 0, low_l = 0, high_w = 0, high_l = 0;
    for (std::size_t i = 0; i < values.size(); ++i) (values[i] > fit.theta ? high_w : low_w) += weights[i];
    for (std::size_t i = 0; i < values.size(); ++i) (values[i] > fit.theta ? high_l : low_l) += weights[i] * labels[i];
    EXPECT_NEAR(fit.below, low_l / low_w, 1e-12) << thresholds;
    EXPECT_NEAR(fit.above, high_l / high_w, 1e-12) << thresholds;
  }
}

TEST(StumpFit, ConstantValuesGiveNoSplit) {
  const std::vector<float> values(10, 2.0f);
  const std::vector<std::int8_t> labels{1, -1, 1, -1, 1, -1, 1, -1, 1, -1};
  const std::vector<double> weights(10, 0.1);
  EXPECT_FALSE(fit_stump(values, labels, weights).valid);
}

// Negatives: none within the margin, inside the image and range; near_fraction of them
// within margin + near_band, and with near_fraction = 0 as many as the uniform share of
// that band predicts.
TEST(MatchSamples, NearMissNegativesFollowTheRequestedShare) {
  const datasets::GroundTruthPair pair = shifted_pair(200, 40, 30, 7);
  const auto near_share = [&](double fraction) {
    training::SamplingParams p;
    p.positives_per_pair = 400;
    p.negatives_per_positive = 20;
    p.near_fraction = fraction;
    p.near_band = 6;
    std::size_t negatives = 0, near = 0;
    for (const training::MatchSample& s : training::sample_pair(pair, datasets::Task::stereo, 0, p)) {
      if (s.label > 0) {
        EXPECT_EQ(s.x1 - s.x2, 30);
        continue;
      }
      const int d = s.x1 - s.x2;
      EXPECT_GT(std::abs(d - 30), 2) << "a negative within the margin";
      EXPECT_GE(s.x2, 0);
      EXPECT_LE(d, 30);  // d_max of the pair is its largest true disparity
      ++negatives;
      near += std::abs(d - 30) <= 2 + 6 ? 1 : 0;
    }
    EXPECT_EQ(negatives, 400u * 20u);
    return static_cast<double>(near) / static_cast<double>(negatives);
  };
  // Uniform d in [0, 30] outside the margin: 6 of the 27 admissible values are near.
  EXPECT_NEAR(near_share(0.0), 6.0 / 27.0, 0.02);
  // Near misses: fraction f plus the uniform draws that land in the band.
  EXPECT_NEAR(near_share(0.5), 0.5 + 0.5 * 6.0 / 27.0, 0.03);
  EXPECT_NEAR(near_share(1.0), 1.0, 1e-12);
}

// Other-surface negatives: a pair whose truth steps from 5 to 20 at x = 50. Every such
// negative takes the other side's disparity, so it lies within the reach of the step;
// the rest of the negatives stay uniform.
TEST(MatchSamples, OtherSurfaceNegativesTakeTheDisparityAcrossANearbyDepthEdge) {
  datasets::GroundTruthPair pair = shifted_pair(100, 30, 20, 3);
  pair.disparity.colRange(20, 50).setTo(5.0f);
  training::SamplingParams p;
  p.positives_per_pair = 300;
  p.negatives_per_positive = 10;
  p.surface_reach = 6;
  const auto negatives = [&](double fraction) {
    p.surface_fraction = fraction;
    std::vector<training::MatchSample> out;
    for (const training::MatchSample& s : training::sample_pair(pair, datasets::Task::stereo, 0, p))
      if (s.label < 0) out.push_back(s);
    return out;
  };
  const std::vector<training::MatchSample> surface = negatives(1.0);
  ASSERT_EQ(surface.size(), 300u * 10u);
  for (const training::MatchSample& s : surface) {
    const int d = s.x1 - s.x2;
    if (s.x1 < 50) {
      EXPECT_EQ(d, 20) << s.x1;
      EXPECT_GE(s.x1, 50 - 6) << "farther from the edge than the reach";
    } else {
      EXPECT_EQ(d, 5) << s.x1;
      EXPECT_LE(s.x1, 49 + 6) << "farther from the edge than the reach";
    }
  }
  // A third of them: the others are uniform over the pixels and disparities.
  std::size_t across = 0;
  const std::vector<training::MatchSample> mixed = negatives(1.0 / 3.0);
  for (const training::MatchSample& s : mixed) across += std::abs(s.x1 - 50) <= 6 && (s.x1 - s.x2 == 5 || s.x1 - s.x2 == 20);
  EXPECT_GT(across, mixed.size() / 3 - mixed.size() / 30);
  EXPECT_LT(across, mixed.size() / 3 + mixed.size() / 10);
  // Only stereo has them, and the shares cannot exceed one together.
  p.near_fraction = 0.8;
  EXPECT_THROW(negatives(0.3), std::invalid_argument);
  p.near_fraction = 0.0;
  p.surface_fraction = 0.5;
  EXPECT_THROW(training::sample_pair(pair, datasets::Task::flow, 0, p), std::invalid_argument);
}

TEST(Boosting, LossStartsAtOneAndNeverRises) {
  TinyTraining t;
  const training::TrainRun run = training::train_matching_model(t.pairs, t.codebooks, t.config);
  ASSERT_EQ(run.losses.size(), 25u);
  EXPECT_EQ(run.losses.front(), 1.0);
  for (std::size_t m = 1; m < run.losses.size(); ++m)
    // GentleBoost's least-squares step never raises the exponential loss of a region (its
    // step lies between 0 and twice the optimal one); rounding a and b to 2^-16 can, by
    // far less than this relative slack.
    EXPECT_LE(run.losses[m], run.losses[m - 1] * (1.0 + 1e-6)) << "round " << m;
  EXPECT_LT(run.losses.back(), 0.6);
  EXPECT_EQ(run.model.stumps.size(), 24u);
  EXPECT_GT(run.positives, 0u);
  EXPECT_EQ(run.negatives, 8 * run.positives);
}

TEST(Boosting, SameSeedSameModelBitForBit) {
  TinyTraining t;
  t.config.boost.rounds = 8;
  const auto a = model::encode_model(training::train_matching_model(t.pairs, t.codebooks, t.config).model);
  const auto b = model::encode_model(training::train_matching_model(t.pairs, t.codebooks, t.config).model);
  EXPECT_EQ(a, b);
  t.config.boost.seed = 2;
  EXPECT_NE(a, model::encode_model(training::train_matching_model(t.pairs, t.codebooks, t.config).model));
}


// Weight trimming leaves out exactly the lightest samples within the share, whole runs of
// tied weights at a time, and keeps every sample at 0.
TEST(Boosting, TrimmingDropsTheLightestSamplesWithinTheShare) {
  const std::vector<double> weights = {0.4, 0.01, 0.2, 0.02, 0.02, 0.3, 0.05};  // sum 1
  EXPECT_EQ(training::trimmed_samples(weights, 0.0), (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(training::trimmed_samples(weights, 0.01), (std::vector<std::uint32_t>{0, 2, 3, 4, 5, 6}));
  // 0.01 + 0.02 would fit 0.04, but its tie 0.02 would not: both ties stay.
  EXPECT_EQ(training::trimmed_samples(weights, 0.04), (std::vector<std::uint32_t>{0, 2, 3, 4, 5, 6}));
  EXPECT_EQ(training::trimmed_samples(weights, 0.05), (std::vector<std::uint32_t>{0, 2, 5, 6}));
  EXPECT_EQ(training::trimmed_samples(weights, 0.5), (std::vector<std::uint32_t>{0, 5}));
}

// A trimmed run still reweights every sample with the chosen stump: its loss curve is the
// model's own (recomputed here from the stumps over all samples), never rising, and the
// run is as deterministic as an untrimmed one.
TEST(Boosting, TrimmedRunsKeepTheModelsOwnLoss) {
  TinyTraining t;
  t.config.boost.rounds = 12;
  t.config.boost.trim_weight = 0.1;
  const training::TrainRun run = training::train_matching_model(t.pairs, t.codebooks, t.config);
  ASSERT_EQ(run.model.stumps.size(), 12u);
  for (std::size_t m = 1; m < run.losses.size(); ++m) EXPECT_LE(run.losses[m], run.losses[m - 1] * (1.0 + 1e-6));
  EXPECT_LT(run.losses.back(), 0.8);
  EXPECT_EQ(model::encode_model(training::train_matching_model(t.pairs, t.codebooks, t.config).model),
            model::encode_model(run.model));
  EXPECT_NE(run.model.training_config.find("\"trim_weight\":0.1"), std::string::npos);
  t.config.boost.trim_weight = 1.0;
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, t.config), std::invalid_argument);
}

TEST(Boosting, MeanShareDecidesWhichRepresentationsAreDrawn) {
  TinyTraining t;
  t.config.boost.rounds = 10;
  const auto mean_stumps = [&](double share) {
    t.config.boost.mean_share = share;
    int count = 0;
    for (const model::Stump& s : training::train_matching_model(t.pairs, t.codebooks, t.config).model.stumps)
      count += s.representation == Representation::texton_mean ? 1 : 0;
    return count;
  };
  EXPECT_EQ(mean_stumps(1.0), 10);
  EXPECT_EQ(mean_stumps(0.0), 0);
  t.config.boost.mean_share = 1.5;
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, t.config), std::invalid_argument);
}

// At mean_share 1 the training set leaves the bags of words out of its stacks (no stump
// can read them). Just below 1 it computes them, while the draws (one unit() per
// dimension either way, none of this seed's this close to 1) pick the same dimensions:
// the stumps and the loss curve must be the same.
TEST(Boosting, LeavingOutTheUnreadBagsOfWordsChangesNoStump) {
  TinyTraining t;
  t.config.boost.rounds = 10;
  t.config.boost.mean_share = 1.0;
  const training::TrainRun without_bags = training::train_matching_model(t.pairs, t.codebooks, t.config);
  t.config.boost.mean_share = 1.0 - 1e-12;
  const training::TrainRun with_bags = training::train_matching_model(t.pairs, t.codebooks, t.config);
  ASSERT_EQ(without_bags.model.stumps.size(), 10u);
  EXPECT_TRUE(std::equal(without_bags.model.stumps.begin(), without_bags.model.stumps.end(),
                         with_bags.model.stumps.begin(), with_bags.model.stumps.end(),
                         [](const model::Stump& a, const model::Stump& b) {
                           return a.representation == b.representation && a.rectangle == b.rectangle &&
                                  a.channel == b.channel && a.absolute == b.absolute && a.theta == b.theta &&
                                  a.a == b.a && a.b == b.b;
                         }));
  EXPECT_EQ(without_bags.losses, with_bags.losses);
}

TEST(Boosting, RectangleDrawReachesTheModelAndIsRecordedOnlyWhenNotTheOriginal) {
  TinyTraining t;
  t.config.boost.rounds = 3;
  const model::Model corner = training::train_matching_model(t.pairs, t.codebooks, t.config).model;
  t.config.rectangles.placement = model::RandomModelParams::Placement::centred;
  const model::Model centred = training::train_matching_model(t.pairs, t.codebooks, t.config).model;
  // The first rectangle is drawn from the same offset and size: centred, its centre is
  // the corner placement's top-left corner (half a unit off for an even side).
  const box::BoxRect& a = corner.rectangles[0][0];
  const box::BoxRect& b = centred.rectangles[0][0];
  EXPECT_EQ(a.x1 - a.x0, b.x1 - b.x0);
  EXPECT_EQ(a.y1 - a.y0, b.y1 - b.y0);
  EXPECT_LE(std::abs(b.x0 + b.x1 - 1 - 2 * a.x0), 1);
  EXPECT_LE(std::abs(b.y0 + b.y1 - 1 - 2 * a.y0), 1);
  const auto& all_a = corner.rectangles[static_cast<std::size_t>(Representation::texton_mean)];
  const auto& all_b = centred.rectangles[static_cast<std::size_t>(Representation::texton_mean)];
  ASSERT_EQ(all_a.size(), all_b.size());
  EXPECT_FALSE(std::equal(all_a.begin(), all_a.end(), all_b.begin(), [](const box::BoxRect& p, const box::BoxRect& q) {
    return p.x0 == q.x0 && p.y0 == q.y0 && p.x1 == q.x1 && p.y1 == q.y1;
  }));
  // Configurations from before the option keep their text, so their fingerprint too.
  EXPECT_EQ(corner.training_config.find("rect_placement"), std::string::npos) << corner.training_config;
  EXPECT_NE(centred.training_config.find("\"rect_placement\":\"centred\""), std::string::npos) << centred.training_config;
  EXPECT_EQ(corner.training_config.find("rect_sizes"), std::string::npos) << corner.training_config;
  t.config.rectangles.sizes = model::RandomModelParams::Sizes::octaves;
  const model::Model octaves = training::train_matching_model(t.pairs, t.codebooks, t.config).model;
  EXPECT_NE(octaves.training_config.find("\"rect_sizes\":\"octaves\""), std::string::npos) << octaves.training_config;
}

TEST(Boosting, ResumedRunEqualsUninterruptedRun) {
  TinyTraining t;
  t.config.boost.rounds = 12;
  testing::TempFolder folder("matchboost-training");
  const std::string checkpoint = folder.file("train.ckpt");
  const training::TrainRun whole = training::train_matching_model(t.pairs, t.codebooks, t.config);

  int rounds_seen = 0;
  const training::TrainRun partial = training::train_matching_model(
      t.pairs, t.codebooks, t.config, checkpoint, 100, {}, [&] { return ++rounds_seen == 5; });
  EXPECT_EQ(partial.model.stumps.size(), 5u);
  const training::TrainRun resumed = training::train_matching_model(t.pairs, t.codebooks, t.config, checkpoint, 100);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(model::encode_model(resumed.model), model::encode_model(whole.model));
  EXPECT_EQ(resumed.losses, whole.losses);

  // A shorter model from the longer run's checkpoint, without building anything.
  training::TrainConfig shorter = t.config;
  shorter.boost.rounds = 7;
  const training::TrainRun cut = training::train_matching_model(t.pairs, t.codebooks, shorter, checkpoint, 100);
  ASSERT_EQ(cut.model.stumps.size(), 7u);
  EXPECT_TRUE(std::equal(cut.model.stumps.begin(), cut.model.stumps.end(), whole.model.stumps.begin(),
                         [](const model::Stump& a, const model::Stump& b) {
                           return a.representation == b.representation && a.rectangle == b.rectangle &&
                                  a.channel == b.channel && a.theta == b.theta && a.a == b.a && a.b == b.b;
                         }));
  EXPECT_EQ(cut.losses, std::vector<double>(whole.losses.begin(), whole.losses.begin() + 8));
  EXPECT_EQ(cut.positives, 0u);

  training::TrainConfig other = t.config;
  other.sampling.margin = 3.0;
  EXPECT_THROW(training::train_matching_model(t.pairs, t.codebooks, other, checkpoint), std::runtime_error);
}

TEST(Checkpoint, CorruptedFilesAreRejected) {
  TinyTraining t;
  t.config.boost.rounds = 2;
  testing::TempFolder folder("matchboost-training");
  const std::string path = folder.file("c.ckpt");
  training::train_matching_model(t.pairs, t.codebooks, t.config, path);
  std::string bytes = io::read_file(path);
  const auto write = [&](const std::string& name, const std::string& content) {
    const std::string p = folder.file(name);
    io::write_file_atomically(p, std::span(reinterpret_cast<const unsigned char*>(content.data()), content.size()));
    return p;
  };
  EXPECT_NO_THROW(training::load_checkpoint(path));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  EXPECT_THROW(training::load_checkpoint(write("flip.ckpt", flipped)), std::runtime_error);
  EXPECT_THROW(training::load_checkpoint(write("short.ckpt", bytes.substr(0, bytes.size() - 9))), std::runtime_error);
  std::string version = bytes;
  version[8] = 2;
  EXPECT_THROW(training::load_checkpoint(write("v2.ckpt", version)), std::runtime_error);
}

// Fraction of pixels whose winner-take-all disparity is within 1 px of the truth.
double accuracy(const model::Model& m, const datasets::GroundTruthPair& p, int d_max) {
  const Matcher matcher(m, {ComputePath::cpu, "", false});
  const std::vector<float> cost = matcher.cost_volume(p.first, p.second, stereo_candidates(0, d_max));
  const cv::Mat d = winner_take_all({p.first.cols, p.first.rows, d_max + 1, 0, cost});
  int good = 0, known = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float truth = p.disparity.at<float>(y, x);
      if (!std::isfinite(truth)) continue;
      ++known;
      good += std::fabs(d.at<float>(y, x) - truth) <= 1.0f ? 1 : 0;
    }
  return static_cast<double>(good) / known;
}

TEST(Training, TinyStereoModelBeatsARandomModelOnHeldOutPairs) {
  TinyTraining t;
  t.config.boost.rounds = 40;
  const model::Model trained = training::train_matching_model(t.pairs, t.codebooks, t.config).model;
  model::RandomModelParams random_params = t.config.rectangles;
  random_params.stumps = 40;
  const model::Model random = model::random_model(t.codebooks, random_params);
  for (const int d : {4, 6}) {
    const datasets::GroundTruthPair held_out = shifted_pair(72, 48, d, 900 + static_cast<std::uint64_t>(d));
    const double trained_accuracy = accuracy(trained, held_out, 12), random_accuracy = accuracy(random, held_out, 12);
    EXPECT_GT(trained_accuracy, 0.6) << "d = " << d;
    EXPECT_GT(trained_accuracy, random_accuracy + 0.3) << "d = " << d;
  }
}

}  // namespace
}  // namespace matchboost
