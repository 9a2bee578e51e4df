#pragma once
// What `matchboost stereo|flow|change` and `matchboost batch` write for one pair: the
// cost volume (cost.npy), its sidecar (cost.json) and what each problem derives from
// it (README "Outputs"). One writer, so a batch's pair folder holds exactly the files
// the single command writes.
#include "host/io/npy.hpp"
#include "host/matcher.hpp"
#include "kernels_ref/mean_field.hpp"
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <optional>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace matchboost {

// A problem and its candidates, with how the volume's shape and sidecar describe them.
struct MatchSpec {
  std::string mode;                        // "stereo", "flow", "change"
  std::vector<CandidateOffset> candidates;
  std::vector<std::size_t> volume_shape;   // after (H, W): (D) or (Dy, Dx) or ()
  std::string candidate_json;              // the candidate range, as JSON members
  int d_min = 0, d_max = 0;                // stereo
  int flow_range = 0;                      // flow
};

// std::invalid_argument for an empty or inverted range (the commands check first).
MatchSpec stereo_spec(int d_min, int d_max);
MatchSpec flow_spec(int range, int stride);
MatchSpec change_spec();

struct OutputSettings {
  io::NpyDtype dtype = io::NpyDtype::float32;
  bool write_volume = true;  // false: no cost.npy (the derived outputs only)
  // Stereo: regularise with the fully connected CRF and write its outputs too
  // (disparity_crf.pfm, confidence.png, preview_crf.png).
  std::optional<CrfParams> crf;
  // With crf: also regularise the right view and write disparity_crf_lrc.pfm, the CRF
  // disparities the right view's CRF confirms within 1 px, NaN elsewhere (twice the CRF's
  // time).
  bool crf_left_right_check = false;
};
const char* dtype_name(io::NpyDtype dtype);  // "float32", "float16"

// Where the volume came from, as the sidecar records it.
struct MatchProvenance {
  std::string left_path, right_path, model_path, model_hash;
  ComputePath path = ComputePath::vulkan;
  std::string path_reason;  // why that path ran (PathChoice::reason)
  double scale = 1.0;  // the images were resized by this before matching
  // The Vulkan device that computed the volume (null on the CPU paths); the CRF runs there too.
  const vk::Context* device = nullptr;
};

// The names of the files write_match_outputs writes for `mode`, in the order it writes
// them; throws std::invalid_argument for an unknown mode.
std::vector<std::string> match_output_files(const std::string& mode, const OutputSettings& settings);

// Writes every output of `spec.mode` into the existing folder `out_dir`, each file
// atomically; `cost` is Matcher::cost_volume's of `first` and `second` (the CRF's colour
// features: `first`, and `second` for the right view's CRF of the left-right check). Returns a one-line summary of the result
// (e.g. the share of pixels that pass inverse matching). Throws std::runtime_error
// naming the file that cannot be written.
std::string write_match_outputs(const std::string& out_dir, const MatchSpec& spec, const OutputSettings& settings,
                                const MatchProvenance& provenance, const cv::Mat& first, const cv::Mat& second,
                                std::span<const float> cost);

}  // namespace matchboost
