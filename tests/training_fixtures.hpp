#pragma once
// Small synthetic training problems shared by the trainer's tests.
#include "host/datasets/dataset.hpp"
#include "host/training/trainer.hpp"

#include <cstdint>
#include <vector>

namespace matchboost::testing {

// A left image and its right view at constant disparity d: right(x) = left(x + d), so
// left x matches right x - d; the right view's last d columns are new texture. Known
// disparity everywhere the match exists.
datasets::GroundTruthPair shifted_pair(int width, int height, int d, std::uint64_t seed);

// Three shifted pairs (d = 3, 5, 7), vocabularies sampled from the first, and a
// configuration small enough for a test: 300 positives x 8 negatives per pair, 24
// rounds of 8 dimensions, 40 rectangles per representation.
struct TinyTraining {
  std::vector<datasets::GroundTruthPair> pairs;
  std::vector<codebook::Codebook> codebooks;
  training::TrainConfig config;
  TinyTraining();
};

}  // namespace matchboost::testing
