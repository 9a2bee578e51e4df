#include "host/training/boosting.hpp"

#include "host/training/stump_fit.hpp"
#include "util/parallel.hpp"
#include "util/splitmix64.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost::training {

namespace {

std::int32_t to_fixed(double v) { return static_cast<std::int32_t>(std::lround(v * static_cast<double>(model::kStumpOne))); }

std::vector<FeatureDimension> draw_dimensions(const RectangleSets& rectangles,
                                              const std::array<std::uint32_t, kRepresentations>& channels,
                                              const BoostParams& params, int round, int attempt, int count) {
  // Round m's first draw uses stream m of the seed; redraws (attempt > 0) streams above 2^32.
  const std::uint64_t stream = static_cast<std::uint64_t>(round) + (static_cast<std::uint64_t>(attempt) << 32);
  codebook::SplitMix64 rng(codebook::derive_seed(params.seed, stream));
  std::vector<FeatureDimension> out;
  for (int k = 0; k < count; ++k) {
    std::size_t r = 0;
    if (!params.mean_share)
      r = static_cast<std::size_t>(rng.below(kRepresentations));
    else if (rng.unit() < *params.mean_share)
      r = static_cast<std::size_t>(Representation::texton_mean);
    else
      r = static_cast<std::size_t>(rng.below(kBagsOfWords));
    FeatureDimension d;
    d.representation = static_cast<Representation>(r);
    d.rectangle = static_cast<std::uint32_t>(rng.below(rectangles[r].size()));
    d.channel = static_cast<std::uint32_t>(rng.below(channels[r]));
    d.absolute = params.absolute_fraction > 0.0 && rng.unit() < params.absolute_fraction;
    out.push_back(d);
  }
  return out;
}

}  // namespace

std::vector<std::uint32_t> trimmed_samples(std::span<const double> weights, double trim_weight) {
  std::vector<std::uint32_t> kept;
  if (!(trim_weight > 0.0)) {
    kept.resize(weights.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = static_cast<std::uint32_t>(i);
    return kept;
  }
  std::vector<double> sorted(weights.begin(), weights.end());
  std::sort(sorted.begin(), sorted.end());
  double total = 0.0;
  for (const double w : sorted) total += w;
  // The cut: the largest weight whose lighter-or-equal samples stay within the share.
  double dropped = 0.0, cut = -1.0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (dropped + sorted[i] > trim_weight * total) break;
    dropped += sorted[i];
    // Only whole runs of equal weights are dropped, so ties at the cut are kept together.
    if (i + 1 == sorted.size() || sorted[i + 1] != sorted[i]) cut = sorted[i];
  }
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (weights[i] > cut) kept.push_back(static_cast<std::uint32_t>(i));
  return kept;
}

BoostState initial_state(const TrainingSet& set) {
  BoostState state;
  const double positive = 0.5 / static_cast<double>(set.positives()), negative = 0.5 / static_cast<double>(set.negatives());
  for (const MatchSample& s : set.samples()) state.weights.push_back(s.label > 0 ? positive : negative);
  state.losses.push_back(1.0);
  return state;
}

bool draws_bags_of_words(const BoostParams& params) {
  return !params.mean_share || *params.mean_share < 1.0;  // draw_dimensions: unit() < share, unit() in [0, 1)
}

void boost(const TrainingSet& set, const RectangleSets& rectangles,
           const std::array<std::uint32_t, kRepresentations>& channels, const BoostParams& params, BoostState& state,
           const std::function<bool(const BoostState&)>& on_round) {
  if (params.rounds < 0 || params.dimensions_per_round < 1 || params.max_thresholds < 1 ||
      !(params.absolute_fraction >= 0.0 && params.absolute_fraction <= 1.0) ||
      (params.mean_share && !(*params.mean_share >= 0.0 && *params.mean_share <= 1.0)) ||
      !(params.trim_weight >= 0.0 && params.trim_weight < 1.0))
    throw std::invalid_argument("boosting parameters out of range");
  for (std::size_t r = 0; r < kRepresentations; ++r)
    if (rectangles[r].empty() || channels[r] == 0) throw std::invalid_argument("boosting: a representation has no rectangle or channel");
  const std::span<const MatchSample> samples = set.samples();
  if (state.weights.size() != samples.size()) throw std::invalid_argument("boosting: the state belongs to another training set");
  std::vector<std::int8_t> labels(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) labels[i] = samples[i].label;

  std::vector<std::int32_t> outputs(samples.size());
  const bool trimming = params.trim_weight > 0.0;
  // A draw whose every dimension is constant on the samples gives no split; the next
  // draw of the same round is taken (attempt counts into the seed).
  for (int round = static_cast<int>(state.stumps.size()); round < params.rounds; ++round) {
    // The samples this round's fits see, and their labels and weights.
    std::vector<std::uint32_t> subset;
    std::vector<std::int8_t> subset_labels;
    std::vector<double> subset_weights;
    if (trimming) {
      subset = trimmed_samples(state.weights, params.trim_weight);
      for (const std::uint32_t i : subset) {
        subset_labels.push_back(labels[i]);
        subset_weights.push_back(state.weights[i]);
      }
    }
    const std::span<const std::int8_t> fit_labels = trimming ? std::span<const std::int8_t>(subset_labels) : labels;
    const std::span<const double> fit_weights = trimming ? std::span<const double>(subset_weights) : state.weights;
    StumpFit best;
    FeatureDimension chosen;
    for (int attempt = 0; !best.valid; ++attempt) {
      if (attempt == 100) throw std::runtime_error("boosting: 100 draws of feature dimensions gave no usable split");
      const std::vector<FeatureDimension> dims =
          draw_dimensions(rectangles, channels, params, round, attempt, params.dimensions_per_round);
      std::vector<StumpFit> fits(dims.size());
      parallel_for(0, static_cast<std::ptrdiff_t>(dims.size()), [&](std::ptrdiff_t k) {
        std::vector<float> values(fit_labels.size());
        set.evaluate(rectangles, dims[static_cast<std::size_t>(k)], subset, values);
        fits[static_cast<std::size_t>(k)] = fit_stump(values, fit_labels, fit_weights, params.max_thresholds);
      });
      for (std::size_t k = 0; k < dims.size(); ++k)
        if (fits[k].valid && (!best.valid || fits[k].gain > best.gain)) {
          best = fits[k];
          chosen = dims[k];
        }
    }

    model::Stump stump;
    stump.representation = chosen.representation;
    stump.rectangle = chosen.rectangle;
    stump.channel = chosen.channel;
    stump.absolute = chosen.absolute;
    stump.theta = best.theta;
    stump.b = to_fixed(best.below);
    stump.a = to_fixed(best.above) - stump.b;
    set.stump_outputs(rectangles, stump, outputs);

    double total = 0.0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double h = static_cast<double>(outputs[i]) / static_cast<double>(model::kStumpOne);
      state.weights[i] *= std::exp(-static_cast<double>(labels[i]) * h);
      total += state.weights[i];
    }
    for (double& w : state.weights) w /= total;
    state.log_loss += std::log(total);
    state.losses.push_back(std::exp(state.log_loss));
    state.stumps.push_back(stump);
    if (on_round && !on_round(state)) return;
  }
}

}  // namespace matchboost::training
