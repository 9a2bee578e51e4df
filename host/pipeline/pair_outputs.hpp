#pragma once
// What `matchboost stereo|flow|change` and `matchboost batch` write for one pair: the
// cost volume (cost.npy), its sidecar (cost.json) and what each problem derives from
// it (README "Outputs"). One writer, so a batch's pair folder holds exactly the files
// the single command writes.
#include "host/io/npy.hpp"
#include "host/pipeline/compute_path.hpp"
#include "host/pipeline/match_pair.hpp"

#include <string>
#include <vector>

namespace matchboost {

struct OutputFiles {
  io::NpyDtype dtype = io::NpyDtype::float32;
  bool write_volume = true;  // false: no cost.npy (the derived outputs only)
};
const char* dtype_name(io::NpyDtype dtype);  // "float32", "float16"

// Where the volume came from, as the sidecar records it.
struct MatchProvenance {
  std::string left_path, right_path, model_path, model_hash;
  ComputePath path = ComputePath::vulkan;
  std::string path_reason;  // why that path ran (PathChoice::reason)
  double scale = 1.0;       // the images were resized by this before matching
};

// The names of the files write_pair_outputs writes for `task`, in the order it writes
// them.
std::vector<std::string> pair_output_files(Task task, const OutputFiles& files,
                                           const Regularisation& regularisation);

// Writes every output of `result` into the existing folder `out_dir`, each file
// atomically. Throws std::runtime_error naming the file that cannot be written.
void write_pair_outputs(const std::string& out_dir, const MatchResult& result, const OutputFiles& files,
                        const MatchProvenance& provenance);

}  // namespace matchboost
