#pragma once
// `matchboost batch`: every pair of a manifest shard through one model load and one
// device set-up per worker, with nothing lost and nothing half-done.
//
// Each worker owns a Matcher (one per --devices entry; one worker on the CPU paths) and
// preparation threads (--prepare-threads) that, for the pairs ahead, checks the completion record, decodes
// both images and builds their representation stacks while the worker evaluates the
// current pair's cost volume and writes its outputs. Workers take pairs from one shared
// sequence, so a slow pair does not hold the others up.
//
// A pair's failure (a missing or unreadable image, sizes that differ, a range wider than
// the image, an error while evaluating it) is reported with its manifest line and
// reason and the batch goes on. An error writing outputs (an unwritable folder, a full
// disk) stops the batch: it would fail every pair that follows.

#include "host/batch/manifest.hpp"
#include "host/batch/report.hpp"
#include "host/batch/shard.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/pipeline/pair_outputs.hpp"

#include <functional>
#include <string>
#include <vector>

namespace matchboost::batch {

// The log's folder inside the output folder; no pair may take this name.
inline constexpr const char* kLogFolderName = "batch-logs";

struct BatchOptions {
  std::vector<ManifestPair> pairs;  // the whole manifest (or dataset listing); the shard picks from it
  // What ManifestPair::line counts, in failure messages: "line" of a manifest, "pair" of
  // a dataset listing (dataset_pairs.hpp).
  std::string position_label = "line";
  Shard shard;
  MatchSpec spec;
  OutputFiles output;
  Regularisation regularisation;  // a CRF: stereo or flow
  double scale = 1.0;        // both images resized by this before matching (datasets::scaled_size)
  std::string model_path;
  std::string out_dir;
  ComputePath path = ComputePath::vulkan;
  std::string path_reason;               // why that path runs (PathChoice::reason), for the log and cost.json
  std::vector<std::string> devices{""};  // Vulkan: one worker per entry (vk::ContextOptions::device)
  bool validation = false;
  int prefetch = 1;                      // pairs prepared ahead per worker; 0 = one stage after the other
  int prepare_threads = 1;               // per worker (prefetch >= 1): pairs prepared at the same time
  std::string log_path;                  // "" = <out>/batch-logs/shard-K-of-N.jsonl
  bool terminal = false;                 // progress bar instead of plain lines
  // Called after each pair is reported (a done pair is then recorded in its done.json),
  // on the thread of the worker that ran it, so possibly on several threads at once.
  std::function<void(const PairReport&)> on_pair_reported;
};

// The settings a pair's completion record holds (completion.hpp): everything that
// shapes its outputs' bytes, the scale and the CRF's parameters included.
std::string pair_settings_json(const BatchOptions& options, const ManifestPair& pair, const std::string& model_hash);

// Runs the shard; returns the totals. Throws std::runtime_error for what stops the batch
// (the model, the output folder, a write error), after the workers stopped.
BatchTotals run_batch(const BatchOptions& options);

}  // namespace matchboost::batch
