#include "host/training/trainer.hpp"

#include "host/io/json_writer.hpp"
#include "host/stumps/classifier.hpp"
#include "host/training/checkpoint.hpp"
#include "host/training/training_set.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>

namespace matchboost::training {

namespace {


// What a checkpoint must agree with: the configuration, the codebooks and the pairs. Not
// the number of rounds: round m does not depend on how many follow, so a run may be
// extended, or a shorter model taken from a longer run's checkpoint.
std::string fingerprint(TrainConfig config, const std::vector<codebook::Codebook>& codebooks,
                        std::span<const datasets::GroundTruthPair> pairs) {
  config.boost.rounds = 0;
  std::string names;
  for (const datasets::GroundTruthPair& p : pairs) {
    names += p.name;
    names += ';';
  }
  const std::vector<unsigned char> books = codebook::encode_codebooks(codebooks);
  const std::span<const unsigned char> name_bytes(reinterpret_cast<const unsigned char*>(names.data()), names.size());
  char hashes[64];
  std::snprintf(hashes, sizeof hashes, "%016llx/%016llx", static_cast<unsigned long long>(codebook::fnv1a64(books)),
                static_cast<unsigned long long>(codebook::fnv1a64(name_bytes)));
  std::string out = config_json(config);
  out += ' ';
  out += hashes;
  return out;
}

// The stacks the training set computes: the bags of words only where the draws can pick
// them. Left out (mean_share 1, as the shipped stereo and change recipes), they cost no
// descriptors, soft assignment or integral images, most of a stack's time and memory,
// and nothing the boosting reads changes.
StackConfig training_stack_config(const model::Model& skeleton, const BoostParams& boost) {
  StackConfig config = stack_config_for(skeleton);
  if (!draws_bags_of_words(boost)) config.computed_bags.fill(false);
  return config;
}

}  // namespace

std::string config_json(const TrainConfig& c) {
  const SamplingParams& s = c.sampling;
  const BoostParams& b = c.boost;
  const model::RandomModelParams& r = c.rectangles;
  std::string j = "{\"trainer\":\"gentleboost\",\"task\":\"" + std::string(datasets::task_name(c.task)) + "\"";
  j += ",\"data\":" + JsonObject::quote(c.data);
  j += ",\"seed\":" + std::to_string(b.seed);
  j += ",\"rounds\":" + std::to_string(b.rounds);
  j += ",\"dimensions_per_round\":" + std::to_string(b.dimensions_per_round);
  j += ",\"max_thresholds\":" + std::to_string(b.max_thresholds);
  j += ",\"absolute_fraction\":" + std::to_string(b.absolute_fraction);
  // Only when set: configurations from before the option keep their text (and fingerprint).
  if (b.mean_share) j += ",\"mean_share\":" + std::to_string(*b.mean_share);
  if (b.trim_weight > 0.0) j += ",\"trim_weight\":" + std::to_string(b.trim_weight);
  j += ",\"positives_per_pair\":" + std::to_string(s.positives_per_pair);
  j += ",\"negatives_per_positive\":" + std::to_string(s.negatives_per_positive);
  j += ",\"margin\":" + std::to_string(s.margin);
  j += ",\"near_fraction\":" + std::to_string(s.near_fraction);
  j += ",\"near_band\":" + std::to_string(s.near_band);
  if (s.surface_fraction > 0.0) {  // only when on, as mean_share
    j += ",\"surface_fraction\":" + std::to_string(s.surface_fraction);
    j += ",\"surface_reach\":" + std::to_string(s.surface_reach);
  }
  j += ",\"flow_range\":" + std::to_string(s.flow_range);
  j += ",\"change_per_pair\":" + std::to_string(s.change_per_pair);
  // What hard-negative mining (removed: it raised the unary bad-2 rate, docs/models.md)
  // recorded when off, so that the shipped models' recipes still write their bytes.
  j += ",\"hard_negative_rounds\":[],\"hard_negatives_per_positive\":1";
  j += ",\"cell\":" + std::to_string(c.cell);
  j += ",\"rectangles_per_representation\":" + std::to_string(r.rectangles_per_representation);
  j += ",\"max_offset_cells\":" + std::to_string(r.max_offset_cells);
  j += ",\"max_size_cells\":" + std::to_string(r.max_size_cells);
  j += ",\"max_offset_pixels\":" + std::to_string(r.max_offset_pixels);
  j += ",\"max_size_pixels\":" + std::to_string(r.max_size_pixels);
  // Only when not the original draw: configurations from before these options keep
  // their text (and fingerprint).
  if (r.placement == model::RandomModelParams::Placement::centred) j += ",\"rect_placement\":\"centred\"";
  if (r.sizes == model::RandomModelParams::Sizes::octaves) j += ",\"rect_sizes\":\"octaves\"";
  if (r.pixel_share > 0.0) j += ",\"pixel_share\":" + std::to_string(r.pixel_share);
  if (c.fine.count() > 0) j += ",\"fine_channels\":" + JsonObject::quote(features::fine_channels_text(c.fine));
  j += "}";
  return j;
}

TrainRun train_matching_model(std::span<const datasets::GroundTruthPair> pairs,
                              std::vector<codebook::Codebook> codebooks, const TrainConfig& config,
                              const std::string& checkpoint_path, int checkpoint_every, const TrainCallbacks& callbacks,
                              const std::function<bool()>& stop) {
  if (pairs.empty()) throw std::invalid_argument("training: no training pairs");
  if (checkpoint_every < 1) throw std::invalid_argument("training: checkpoint interval must be at least 1 round");
  const std::string print = fingerprint(config, codebooks, pairs);

  TrainRun run;
  model::Model skeleton;
  std::optional<BoostState> resumed_state;
  if (!checkpoint_path.empty() && std::filesystem::exists(checkpoint_path)) {
    Checkpoint c = load_checkpoint(checkpoint_path);
    if (c.fingerprint != print)
      throw std::runtime_error(checkpoint_path + ": checkpoint of a different training run (configuration, data or "
                               "codebooks differ); remove it to start afresh");
    skeleton = std::move(c.model);
    resumed_state = std::move(c.state);
    run.resumed = true;
    const auto rounds = static_cast<std::size_t>(config.boost.rounds);
    if (resumed_state->stumps.size() >= rounds) {
      // Already there: the first `rounds` stumps are exactly the model of a run that
      // stopped at `rounds`; no features need building.
      run.model = std::move(skeleton);
      run.model.stumps.assign(resumed_state->stumps.begin(), resumed_state->stumps.begin() + static_cast<std::ptrdiff_t>(rounds));
      run.model.training_config = config_json(config);
      run.losses.assign(resumed_state->losses.begin(), resumed_state->losses.begin() + static_cast<std::ptrdiff_t>(rounds) + 1);
      model::validate(run.model);
      return run;
    }
  } else {
    skeleton.codebooks = std::move(codebooks);
    skeleton.cell = config.cell;
    skeleton.fine = config.fine;
    model::RandomModelParams rect_params = config.rectangles;
    codebook::SplitMix64 rng(codebook::derive_seed(config.boost.seed, 0x52454354u));  // "RECT"
    skeleton.rectangles = model::random_rectangles(rect_params, rng);
  }
  skeleton.training_config = config_json(config);
  model::validate(skeleton);

  TrainingSet set(pairs, config.task, training_stack_config(skeleton, config.boost), config.sampling, callbacks.on_pair);
  BoostState state = resumed_state ? std::move(*resumed_state) : initial_state(set);
  if (state.weights.size() != set.samples().size())
    throw std::runtime_error(checkpoint_path + ": checkpoint holds " + std::to_string(state.weights.size()) +
                             " sample weights but the data gives " + std::to_string(set.samples().size()));

  std::array<std::uint32_t, kRepresentations> channels{};
  for (int r = 0; r < kRepresentations; ++r)
    channels[static_cast<std::size_t>(r)] = model::channel_count(skeleton, static_cast<Representation>(r));

  auto write_checkpoint = [&](const BoostState& s) {
    if (checkpoint_path.empty()) return;
    Checkpoint c{print, skeleton, s};
    c.model.stumps = s.stumps;
    save_checkpoint(checkpoint_path, c);
  };
  bool stopped = false;
  const auto on_round = [&](const BoostState& s) {
    if (callbacks.on_round) callbacks.on_round(s);
    stopped = stop && stop();
    if (stopped || s.stumps.size() % static_cast<std::size_t>(checkpoint_every) == 0) write_checkpoint(s);
    return !stopped;
  };
  boost(set, skeleton.rectangles, channels, config.boost, state, on_round);
  write_checkpoint(state);
  run.positives = set.positives();
  run.negatives = set.negatives();

  run.model = std::move(skeleton);
  run.model.stumps = state.stumps;
  run.losses = state.losses;
  model::validate(run.model);
  return run;
}

}  // namespace matchboost::training
