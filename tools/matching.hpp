#pragma once
// What `matchboost stereo`, `flow`, `change` and `batch` share on the command line: the
// model, output and evaluation-path options, the candidate ranges of each mode, and the
// single-pair run (read the pair and the model, compute the volume, write the outputs).

#include "host/model/model.hpp"
#include "host/pipeline/match_pair.hpp"
#include "host/pipeline/pair_outputs.hpp"
#include "tools/cli.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <span>
#include <string>

namespace matchboost::tools {

// --model, --out, --volume-dtype, --no-volume.
void add_model_and_output_options(cli::ArgParser& parser);
// --path and --device: where the kernels run (host/pipeline/compute_path.hpp).
void add_path_options(cli::ArgParser& parser);
// --min-disparity, --max-disparity / --flow-range, --flow-stride.
void add_stereo_range_options(cli::ArgParser& parser);
void add_flow_range_options(cli::ArgParser& parser);

// The spec of `task` from the range options (UsageError for a bad range); --flow-range
// auto is the range a flow model was trained with (model/training_record.hpp), else 8.
MatchSpec spec_from_options(const cli::ArgParser& parser, Task task, const model::Model& model);
// What --path and --device ask for (UsageError for an unknown path); `devices`, when
// not empty, replaces --device's one selector (batch --devices).
PathRequest path_request_from_options(const cli::ArgParser& parser, std::vector<std::string> devices = {});
// The request resolved by the default rule, announced in one line ("path: cpu (why)");
// UsageError when it contradicts itself.
PathChoice choose_and_announce_path(const PathRequest& request, const std::string& command);
// --volume-dtype and --no-volume (UsageError for an unknown dtype).
OutputFiles output_files_from_options(const cli::ArgParser& parser);
// --model and --out, both required (UsageError).
std::string required_option(const cli::ArgParser& parser, const std::string& command, const std::string& name,
                            const std::string& value_name);

// --scale: resize both images before matching; auto (the default) is the scale the model
// was trained at, 1 where it does not say.
void add_scale_option(cli::ArgParser& parser);
// --scale's value (UsageError unless auto or positive).
double scale_from_options(const cli::ArgParser& parser, const model::Model& model);

// One matched pair, for what a command does after the standard outputs (scoring).
struct MatchedPair {
  cv::Mat first, second;  // as matched (after --scale)
  cv::Size full_size;     // as read
  std::string first_path, out_dir;
  const MatchResult& result;
};

// `matchboost stereo|flow|change LEFT RIGHT`: reads --model and the pair (resized by
// --scale), takes the spec of `task` from the range options, computes the volume on the chosen path and derives the results with
// per-stage timings, writes every output into --out (as `files` say), then calls
// `after` (if any).
int run_match_command(const cli::ArgParser& parser, Task task, const OutputFiles& files,
                      const Regularisation& regularisation, const std::function<void(const MatchedPair&)>& after = {});

}  // namespace matchboost::tools
