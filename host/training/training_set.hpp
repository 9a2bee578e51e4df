#pragma once
// The training pairs' representation stacks and samples, and the classifier's feature
// dimensions evaluated on every sample through the integral images (paper: "the large
// dimensional feature representations are not kept in memory, but rather evaluated as
// needed"). Feature values follow the evaluator's edge rule exactly (common window,
// shaders/include/stump.inc), so what boosting fits is what the cost volume computes.
#include "host/datasets/dataset.hpp"
#include "host/model/model.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/training/match_samples.hpp"

#include <array>
#include <functional>
#include <span>
#include <vector>

namespace matchboost::training {

// One dimension of Phi(I1, x1) - Phi(I2, x2): a representation, one of its rectangles
// and one of its channels.
struct FeatureDimension {
  Representation representation = Representation::texton_mean;
  std::uint32_t rectangle = 0;
  std::uint32_t channel = 0;
  bool absolute = false;  // the stump's test is on |Phi1 - Phi2|
};

using RectangleSets = std::array<std::vector<box::BoxRect>, kRepresentations>;

class TrainingSet {
 public:
  // Builds both stacks of every pair on the CPU reference path and draws its samples;
  // `on_pair(i, count)` (optional) is called as each pair is done. Throws when a pair
  // yields no sample.
  TrainingSet(std::span<const datasets::GroundTruthPair> pairs, datasets::Task task, const StackConfig& config,
              const SamplingParams& sampling, const std::function<void(std::size_t, std::size_t)>& on_pair = {});

  std::span<const MatchSample> samples() const { return samples_; }
  std::size_t positives() const { return positives_; }
  std::size_t negatives() const { return samples_.size() - positives_; }
  std::size_t pair_count() const { return stacks_.size(); }
  const RepresentationStack& first_stack(std::uint32_t pair) const { return stacks_.at(pair).first; }
  const RepresentationStack& second_stack(std::uint32_t pair) const { return stacks_.at(pair).second; }

  // values[i] = mean over the common window of channel `dim.channel` at x1 in image 1
  // minus the same at x2 in image 2, in the representation's real units (occurrences
  // per cell, texton response units), for sample i; kAlwaysBelow where the window is
  // empty.
  void evaluate(const RectangleSets& rectangles, FeatureDimension dim, std::span<float> values) const;
  // The same for the samples `subset` names (ascending indices): values[k] for sample
  // subset[k].
  void evaluate(const RectangleSets& rectangles, FeatureDimension dim, std::span<const std::uint32_t> subset,
                std::span<float> values) const;

  // out[i] = the stump's response on sample i in fixed point, computed exactly as the
  // cost-volume evaluators do (box::stump_value with theta converted per image as
  // stumps_for converts it).
  void stump_outputs(const RectangleSets& rectangles, const model::Stump& stump, std::span<std::int32_t> out) const;

 private:
  struct PairStacks {
    RepresentationStack first, second;
  };
  // per_sample(k, ...) for the k-th sample of `subset` (ascending), or of all samples
  // when subset is empty.
  template <typename PerSample>
  void for_each_sample(const RectangleSets& rectangles, Representation r, std::uint32_t rectangle,
                       std::uint32_t channel, std::span<const std::uint32_t> subset, PerSample&& per_sample) const;

  // A sample's positions on the bags of words' cell grid (x / cell), computed once: an
  // integer division per coordinate was a large part of every evaluation.
  struct CellPositions {
    std::int32_t x1, y1, x2, y2;
  };
  void append_samples(std::span<const MatchSample> more);

  std::vector<PairStacks> stacks_;
  std::vector<MatchSample> samples_;
  std::vector<CellPositions> cell_positions_;  // per sample
  std::size_t positives_ = 0;
};

}  // namespace matchboost::training
