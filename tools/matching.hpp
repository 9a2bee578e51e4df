#pragma once
// What `matchboost stereo`, `flow` and `change` share: reading the pair and the model,
// building both representation stacks, evaluating the classifier over every pixel and
// candidate (device or CPU reference), and writing the cost volume with its sidecar.

#include "host/matcher.hpp"
#include "host/model/model.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/stumps.hpp"
#include "tools/cli.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace matchboost::tools {

// Options every matching subcommand takes.
void add_matching_options(cli::ArgParser& parser);

struct MatchRequest {
  std::string mode;                        // "stereo", "flow", "change"
  std::vector<CandidateOffset> candidates;
  std::vector<std::size_t> volume_shape;   // after (H, W): (D) or (Dy, Dx) or ()
  std::string candidate_json;              // the candidate range, as JSON members
};

struct MatchResult {
  int width = 0, height = 0;
  // cost = -H (lower is better), NaN where the candidate leaves image 2:
  // cost[(y * width + x) * candidates + c].
  std::vector<float> cost;
  std::string out_dir;
  cv::Mat left, right;  // the two images as matched (after --scale)
  cv::Size full_size;   // their size as read
  std::string left_path;
  // The matcher that computed the volume: its evaluation path and, on the Vulkan path,
  // its device, which later stages (the CRF) reuse.
  std::shared_ptr<const Matcher> matcher;
};

// Reads LEFT RIGHT (the two positional arguments), resized by --scale, and --model, builds the stacks on
// the chosen path, computes the volume, writes cost.npy (unless --no-volume) and
// cost.json into --out, and prints a per-stage timing summary.
MatchResult run_matching(const cli::ArgParser& parser, const MatchRequest& request);

}  // namespace matchboost::tools
