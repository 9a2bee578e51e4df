#pragma once
// The pairs of a dataset folder as a batch runs them (`matchboost batch --dataset DIR`):
// every pair of any layout host/datasets/ reads for the task, with or without ground
// truth (Truth::optional: also raw KITTI drives and left/right folders), in list_pairs'
// order (by name), named after PairEntry::name. Only the two images are read by the
// batch; the ground truth is not needed to make cost volumes.

#include "host/batch/manifest.hpp"
#include "host/datasets/dataset.hpp"

#include <string>
#include <vector>

namespace matchboost::batch {

// `line` of each pair is its 1-based position in the listing (what failures report).
// Throws std::runtime_error as list_pairs does (no such folder, no pairs of the task).
std::vector<ManifestPair> dataset_pairs(const std::string& root, datasets::Task task);

}  // namespace matchboost::batch
