#pragma once
// Hard negatives for stereo training (bootstrapping, as Sung & Poggio and Viola & Jones
// train detectors). Winner-take-all fails where a wrong disparity outscores the true
// one, and uniform negatives are rarely those disparities: most of [0, d_max] is easy to
// reject after a few hundred rounds. So before chosen rounds the classifier learnt so far
// is run over every disparity of every training pair (the fast CPU cost volume, bit for
// bit what the evaluators compute), and at the pixel of every positive the
// `per_positive` highest-scoring disparities farther than the margin from the truth
// become new negatives. The paper draws its negatives uniformly only; this is an
// addition, off by default: on Middlebury it raised the unary bad-2 rate
// (docs/models.md).
//
// Mining depends only on the pairs, the positives and the stumps so far, never on the
// weights, so a resumed run repeats it exactly.
#include "host/datasets/dataset.hpp"
#include "host/model/model.hpp"
#include "host/training/training_set.hpp"

#include <span>
#include <vector>

namespace matchboost::training {

struct HardNegativeParams {
  std::vector<int> rounds;  // mine before each of these rounds (ascending, each >= 1); empty: never
  int per_positive = 1;     // disparities taken at each positive's pixel per mining
};

// The new negatives, grouped by pair and sorted within each as sample_pair sorts. `model`
// holds the stumps learnt so far (at least one); `margin` is SamplingParams::margin.
// Stereo only: throws std::invalid_argument for pairs without a disparity map.
std::vector<MatchSample> mine_stereo_negatives(const TrainingSet& set, std::span<const datasets::GroundTruthPair> pairs,
                                               const model::Model& model, double margin, int per_positive);

}  // namespace matchboost::training
