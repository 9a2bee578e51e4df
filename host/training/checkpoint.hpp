#pragma once
// Training checkpoints: everything a killed `matchboost train` needs to resume to the
// same model, bit for bit — the partial model (codebooks, rectangles, stumps so far),
// the sample weights and the loss history — tied to the training configuration by a
// fingerprint, so a checkpoint is never resumed under different settings or data.
//
// File, version 1, little-endian: magic "MBCKPT\0\0", u32 version, u64 payload size P,
// payload (u32 fingerprint length + UTF-8; u64 model-file length + a model file
// (model.hpp); u64 weight count + float64 weights; u64 loss count + float64 losses;
// float64 log loss), then the FNV-1a-64 of everything before it.
#include "host/model/model.hpp"
#include "host/training/boosting.hpp"

#include <string>

namespace matchboost::training {

struct Checkpoint {
  std::string fingerprint;  // the training configuration it belongs to
  model::Model model;       // stumps = state.stumps
  BoostState state;
};

// Written atomically (temporary file, rename): a kill at any moment leaves the previous
// checkpoint or the new one.
void save_checkpoint(const std::string& path, const Checkpoint& checkpoint);

// std::runtime_error naming `path` and the problem for anything but a valid checkpoint.
Checkpoint load_checkpoint(const std::string& path);

}  // namespace matchboost::training
