#pragma once
// GentleBoost over the matching features (paper, "Training the classifier"; Friedman,
// Hastie & Tibshirani 2000): each round draws `dimensions_per_round` random feature
// dimensions (representation uniform or as BoostParams::mean_share says, then rectangle
// and channel uniform), fits the best stump of each on all samples (stump_fit.hpp), keeps
// the best, and reweights w <- w exp(-z h). Positives and negatives start with equal
// total weight (the inverse ratio of their counts), so the result does not depend on how
// many negatives were drawn once there are enough.
//
// a and b are stored in fixed point (kStumpOne); the reweighting uses the stump's
// fixed-point output on each sample as the cost-volume evaluators compute it, so the
// loss recorded is the loss of exactly the model written.
//
// Deterministic: the dimensions of round m come from derive_seed(seed, m), each
// dimension's fit is a fixed function of the data, and ties go to the first drawn. The
// state after any round (stumps, weights, loss) is all a resumed run needs.
#include "host/model/model.hpp"
#include "host/training/training_set.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace matchboost::training {

struct BoostParams {
  int rounds = 5000;
  int dimensions_per_round = 16;
  int max_thresholds = 64;
  // Share of drawn dimensions whose stump tests |Phi1 - Phi2|. All of them by default:
  // on Middlebury (docs/models.md) absolute stumps lowered the unary bad-2 rate from 31 %
  // to 23 % at 500 rounds.
  double absolute_fraction = 1.0;
  // Share of drawn dimensions taken from the average features (texton_mean: the 17
  // texton responses and any fine channels), the rest uniform over the four bags of
  // words. Unset: the representation is uniform over all five, as the paper samples.
  // texton_mean has far fewer channels than the 512 per bag of words but wins most
  // rounds (docs/models.md), so its few dimensions may deserve more of the draws.
  std::optional<double> mean_share;
  // Weight trimming (Friedman, Hastie & Tibshirani 2000, section 9): the drawn dimensions
  // are fitted only on the heaviest samples, leaving out the lightest ones that together
  // carry at most this share of the weight; the chosen stump's outputs and the reweighting
  // still take every sample, so the recorded loss stays the model's. 0: every sample.
  double trim_weight = 0.0;  // in [0, 1)
  std::uint64_t seed = 1;
};

struct BoostState {
  std::vector<model::Stump> stumps;
  std::vector<double> weights;  // per sample, normalised to sum 1
  std::vector<double> losses;   // exponential training loss after each round (1 before the first)
  double log_loss = 0.0;        // log of the last loss, accumulated exactly as the weights were normalised
};

// Whether the draws can pick a bag of words: not when every dimension comes from the
// average texton responses (mean_share 1). The training set then leaves the bags out.
bool draws_bags_of_words(const BoostParams& params);

// The samples a round fits on under weight trimming: ascending indices of every sample
// but the lightest ones whose weights sum to at most trim_weight of the total (ties at the
// cut are kept). All of them when trim_weight is 0.
std::vector<std::uint32_t> trimmed_samples(std::span<const double> weights, double trim_weight);

// The state before the first round: equal total weight per class, no stumps.
BoostState initial_state(const TrainingSet& set);

// A drawn dimension is absolute (model::Stump::absolute) with probability
// absolute_fraction; with 0 the draws are those of a build without absolute stumps.
//
// Runs rounds state.stumps.size() .. params.rounds - 1. After each round calls
// on_round(state) (progress, checkpoints); it returns false to stop early (the state is
// then consistent and resumable).
void boost(const TrainingSet& set, const RectangleSets& rectangles,
           const std::array<std::uint32_t, kRepresentations>& channels, const BoostParams& params, BoostState& state,
           const std::function<bool(const BoostState&)>& on_round = {});

}  // namespace matchboost::training
