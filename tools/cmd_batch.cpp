// `matchboost batch`: the outputs of `matchboost stereo|flow|change` for every pair of a
// manifest, resumable, shardable across processes and machines, isolating bad pairs
// (host/batch/batch_run.hpp).

#include "host/batch/batch_run.hpp"
#include "host/batch/dataset_pairs.hpp"
#include "tools/commands.hpp"
#include "tools/regularisation_options.hpp"
#include "tools/matching.hpp"
#include "tools/mode_option.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>

namespace matchboost::tools {

namespace {

// Exit statuses beyond 0: the number of failed pairs, capped here; a batch that stopped
// on an error that is not one pair's.
constexpr int kMostCountedFailures = 100;
constexpr int kBatchStopped = 101;

// --devices' entries; empty without it.
std::vector<std::string> device_list(const cli::ArgParser& parser) {
  if (parser.is_set("devices") && parser.is_set("device"))
    throw cli::UsageError("batch: give --device or --devices, not both");
  std::vector<std::string> devices;
  if (!parser.is_set("devices")) return devices;
  for (std::string& device : cli::split_commas(parser.get("devices"))) {
    if (device.empty()) throw cli::UsageError("batch: --devices has an empty entry in '" + parser.get("devices") + "'");
    devices.push_back(std::move(device));
  }
  return devices;
}

}  // namespace

int run_batch(std::span<char* const> args) {
  cli::ArgParser parser(
      "batch",
      "Cost volumes and their derived outputs for every pair of a manifest or a dataset folder, as\n"
      "`matchboost stereo|flow|"
      "change` writes them, into <out>/<name>/. One model load and device set-up per worker; the next\n"
      "pairs are decoded and their features built on CPU threads while the current one is evaluated.\n"
      "Every file is written to a temporary file and renamed into place; a finished pair is recorded\n"
      "in <out>/<name>/done.json with the size and FNV-1a-64 of each file. Rerunning the same command\n"
      "skips finished pairs and redoes the rest, so a batch killed at any moment ends, rerun, with\n"
      "exactly the files of an uninterrupted run. A bad pair (missing or unreadable image, sizes that\n"
      "differ, a range wider than the image) is reported with its manifest line and the batch goes on.\n"
      "Log: JSON lines, one per pair, in <out>/batch-logs/shard-K-of-N.jsonl (appended).\n\n"
      "Manifest: one pair per line, FIRST SECOND [NAME], paths relative to the manifest's folder,\n"
      "# comments; NAME defaults to the first path without extension, '/' -> '_'.\n"
      "Dataset (--dataset DIR instead): every pair of the mode's task in any layout `matchboost eval`\n"
      "reads, with or without ground truth, and stereo pairs without any (raw KITTI image_02/data +\n"
      "image_03/data, folders of left.png + right.png or im0.png + im1.png), by name; failures name\n"
      "the pair's position in that order.\n\n"
      "Shards: --shard K/N takes every N-th pair from K; without it, Slurm job arrays\n"
      "(SLURM_ARRAY_TASK_ID, _COUNT, _MIN, _STEP) or Kubernetes Indexed Jobs (JOB_COMPLETION_INDEX\n"
      "with --shard-count) give it; else 0/1.\n\n"
      "Exit status: 0 every pair done (or already done); 1-100 that many pairs failed (100: 100 or\n"
      "more); 101 the batch stopped: an error that is not one pair's (the manifest, the model, an\n"
      "unwritable output folder, a full disk); 2 bad options.");
  parser.option("manifest", "FILE", "", "the pairs (format above; this or --dataset is required)");
  parser.option("dataset", "DIR", "", "the pairs of a dataset folder (any layout above) instead of a manifest");
  parser.option("mode", "stereo|flow|change", "", "what to compute (required)");
  add_model_and_output_options(parser);
  add_stereo_range_options(parser);
  add_flow_range_options(parser);
  add_scale_option(parser);
  add_regularisation_options(parser);
  parser.option("shard", "K/N", "", "take every N-th pair starting at K (0 <= K < N)");
  parser.option("shard-count", "N", "", "number of shards of a Kubernetes Indexed Job (its spec.completions)");
  add_path_options(parser);
  parser.option("devices", "LIST", "", "Vulkan devices, comma-separated (as --device takes them): one worker each");
  parser.option("prefetch", "N", "1", "pairs prepared ahead of the one being evaluated, per worker (0: no overlap)");
  parser.option("prepare-threads", "N", "1", "per worker: pairs prepared at the same time (CPU stages that run serially)");
  parser.option("log", "FILE", "", "JSON-lines log to append to (default <out>/batch-logs/shard-K-of-N.jsonl)");
  parser.flag("validation", "enable the Vulkan validation layer; any message stops the batch");
  if (!parser.parse(args, std::cout)) return 0;

  batch::BatchOptions options;
  if (parser.is_set("manifest") == parser.is_set("dataset"))
    throw cli::UsageError("batch: give one of --manifest FILE and --dataset DIR");
  const std::string manifest = parser.get("manifest"), dataset = parser.get("dataset");
  if ((parser.is_set("manifest") && manifest.empty()) || (parser.is_set("dataset") && dataset.empty()))
    throw cli::UsageError("batch: --manifest and --dataset need a path");
  required_option(parser, "batch", "mode", "stereo|flow|change");
  const Task task = task_from_mode_option(parser);
  options.model_path = required_option(parser, "batch", "model", "FILE");
  options.out_dir = required_option(parser, "batch", "out", "DIR");
  options.output = output_files_from_options(parser);
  options.regularisation = regularisation_from_options(parser, task);
  if (parser.get("scale") != "auto" && !(parser.get_double("scale") > 0.0 && std::isfinite(parser.get_double("scale"))))
    throw cli::UsageError("batch: --scale must be positive");  // before the model is read
  const PathChoice path = choose_and_announce_path(path_request_from_options(parser, device_list(parser)), "batch");
  options.path = path.path;
  options.path_reason = path.reason;
  if (!path.devices.empty()) options.devices = path.devices;
  options.prefetch = parser.get_int("prefetch");
  if (options.prefetch < 0) throw cli::UsageError("batch: --prefetch must be >= 0");
  options.prepare_threads = parser.get_int("prepare-threads");
  if (options.prepare_threads < 1) throw cli::UsageError("batch: --prepare-threads must be >= 1");
  if (options.prepare_threads > 1 && options.prefetch < 1)
    throw cli::UsageError("batch: --prepare-threads above 1 needs --prefetch 1 or more");
  options.log_path = parser.get("log");
  options.validation = parser.is_set("validation");
  options.terminal = isatty(fileno(stdout)) != 0;
  std::optional<int> shard_count;
  if (parser.is_set("shard-count")) shard_count = parser.get_int("shard-count");
  try {
    options.shard = batch::resolve_shard(parser.get("shard"), shard_count, [](const char* name) { return std::getenv(name); });
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("batch: ") + e.what());
  }

  try {
    {  // the model's training scale and flow range are the defaults of --scale and --flow-range
      const model::Model model = model::load_model(options.model_path);
      options.spec = spec_from_options(parser, task, model);
      options.scale = scale_from_options(parser, model);
    }
    if (dataset.empty()) {
      options.pairs = batch::read_manifest(manifest);
    } else {
      options.pairs = batch::dataset_pairs(dataset, options.spec.task);
      options.position_label = "pair";
    }
    std::printf("batch: shard %s (%s) of %zu pairs from %s, mode %s, %s path\n", options.shard.label().c_str(),
                options.shard.source.c_str(), options.pairs.size(), dataset.empty() ? manifest.c_str() : dataset.c_str(),
                datasets::task_name(options.spec.task), compute_path_name(options.path));
    std::fflush(stdout);
    const batch::BatchTotals totals = batch::run_batch(options);
    return std::min(totals.failed, kMostCountedFailures);
  } catch (const cli::UsageError&) {
    throw;  // bad options (the range), exit status 2
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "matchboost batch: stopped: %s\n", e.what());
    return kBatchStopped;
  }
}

}  // namespace matchboost::tools
