#pragma once
// A whole training run (`matchboost train`): rectangle sets, samples and stacks of the
// training pairs, boosting, checkpoints, and the model with its configuration inside.
#include "host/datasets/dataset.hpp"
#include "host/model/model.hpp"
#include "host/model/random_model.hpp"
#include "host/training/boosting.hpp"
#include "host/training/match_samples.hpp"

#include <functional>
#include <span>
#include <string>
#include <vector>

namespace matchboost::training {

struct TrainConfig {
  datasets::Task task = datasets::Task::stereo;
  SamplingParams sampling;
  BoostParams boost;
  // Rectangle sets: rectangles_per_representation and the offset / size bounds are
  // used (the paper's 200 random rectangles per representation); seed = boost.seed.
  model::RandomModelParams rectangles;
  int cell = 4;
  // Fine channels beside the 17 texton responses in the average features (the model
  // records them; none: the paper's features).
  features::FineChannelParams fine;
  std::string data;  // what was trained on (dataset folders and scale), for the record
};

// The configuration as a JSON object (stored in the model and in checkpoints).
std::string config_json(const TrainConfig& config);

struct TrainCallbacks {
  std::function<void(std::size_t done, std::size_t total)> on_pair;  // stacks and samples built
  std::function<void(const BoostState&)> on_round;                    // after every round
};

struct TrainRun {
  model::Model model;
  std::vector<double> losses;  // exponential loss, 1 before the first round, then after each
  std::size_t positives = 0, negatives = 0;
  bool resumed = false;
};

// Trains on `pairs` with `codebooks`. With a checkpoint path, resumes from it when it
// exists (it must belong to the same configuration, data and codebooks — the round count
// aside: otherwise std::runtime_error) and rewrites it every `checkpoint_every` rounds
// and at the end. A checkpoint at or past config.boost.rounds gives the model of its
// first `rounds` stumps at once (positives and negatives are then 0: nothing is built).
// `stop` (optional) is polled after every round: a stopped run writes its checkpoint
// and returns the partial model.
TrainRun train_matching_model(std::span<const datasets::GroundTruthPair> pairs,
                              std::vector<codebook::Codebook> codebooks, const TrainConfig& config,
                              const std::string& checkpoint_path = {}, int checkpoint_every = 100,
                              const TrainCallbacks& callbacks = {}, const std::function<bool()>& stop = {});

}  // namespace matchboost::training
