#include "tools/matching.hpp"

#include "host/datasets/scaling.hpp"
#include "host/model/training_record.hpp"
#include "host/io/image_file.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace matchboost::tools {

namespace {

namespace fs = std::filesystem;

constexpr int kDefaultFlowRange = 8;  // for a model that records no flow range

class StageClock {
 public:
  void lap(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    std::printf("  %-10s %9.1f ms\n", stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }
  // Starts the next lap now: the time since the last lap was reported another way.
  void restart() { last_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

void add_model_and_output_options(cli::ArgParser& parser) {
  parser.option("model", "FILE", "", "classifier model (required; see docs/models.md)");
  parser.option("out", "DIR", "", "output folder, created if missing (required)");
  parser.option("volume-dtype", "float32|float16", "float32", "element type of cost.npy");
  parser.flag("no-volume", "do not write cost.npy (only the derived outputs)");
}

void add_path_options(cli::ArgParser& parser) {
  parser.option("path", "auto|reference|cpu|vulkan", "auto",
                "where the kernels run, each bit for bit the same: the plain CPU reference, the fast CPU\n"
                "path, or Vulkan; auto: Vulkan on a GPU if there is one, else cpu (lavapipe, software\n"
                "Vulkan, only when named: --device lavapipe)");
  parser.option("device", "N|NAME", "",
                "Vulkan device: index (`matchboost devices`), name substring, or lavapipe; implies --path vulkan");
}

void add_stereo_range_options(cli::ArgParser& parser) {
  parser.option("min-disparity", "D", "0", "smallest disparity (may be negative)");
  parser.option("max-disparity", "D", "63", "largest disparity");
}

void add_flow_range_options(cli::ArgParser& parser) {
  parser.option("flow-range", "R", "auto",
                "largest flow component considered, pixels at the --scale size; auto: the range the flow model\n"
                "was trained with (the shipped one's 12), else " + std::to_string(kDefaultFlowRange));
  parser.option("flow-stride", "S", "1", "spacing of the flow candidates, pixels");
}

MatchSpec spec_from_options(const cli::ArgParser& parser, Task task, const model::Model& model) {
  if (task == Task::stereo) {
    const int d_min = parser.get_int("min-disparity"), d_max = parser.get_int("max-disparity");
    if (d_max < d_min) throw cli::UsageError(parser.command() + ": --max-disparity is below --min-disparity");
    return stereo_spec(d_min, d_max);
  }
  if (task == Task::flow) {
    const model::TrainingRecord record = model::training_record(model);
    const int range = parser.get("flow-range") != "auto" ? parser.get_int("flow-range")
                      : record.task == Task::flow && record.flow_range ? *record.flow_range
                                                                        : kDefaultFlowRange;
    const int stride = parser.get_int("flow-stride");
    if (range < 0 || stride < 1)
      throw cli::UsageError(parser.command() + ": --flow-range must be >= 0 and --flow-stride >= 1");
    return flow_spec(range, stride);
  }
  return change_spec();
}

PathRequest path_request_from_options(const cli::ArgParser& parser, std::vector<std::string> devices) {
  PathRequest request;
  if (const std::string& name = parser.get("path"); name != "auto") {
    request.path = compute_path_named(name);
    if (!request.path)
      throw cli::UsageError(parser.command() + ": --path is auto, reference, cpu or vulkan, got '" + name + "'");
  }
  if (!devices.empty())
    request.devices = std::move(devices);
  else if (parser.is_set("device"))
    request.devices = {parser.get("device")};
  return request;
}

PathChoice choose_and_announce_path(const PathRequest& request, const std::string& command) {
  PathChoice choice;
  try {
    choice = choose_compute_path(request);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(command + ": " + e.what() + " (--device goes with --path vulkan)");
  }
  std::printf("%s: path %s (%s)\n", command.c_str(), compute_path_name(choice.path), choice.reason.c_str());
  std::fflush(stdout);
  return choice;
}

OutputFiles output_files_from_options(const cli::ArgParser& parser) {
  const bool half = parser.get_choice("volume-dtype", {"float32", "float16"}) == 1;
  return {half ? io::NpyDtype::float16 : io::NpyDtype::float32, !parser.is_set("no-volume")};
}

std::string required_option(const cli::ArgParser& parser, const std::string& command, const std::string& name,
                            const std::string& value_name) {
  const std::string& value = parser.get(name);
  if (value.empty()) throw cli::UsageError(command + ": --" + name + " " + value_name + " is required");
  return value;
}

void add_scale_option(cli::ArgParser& parser) {
  parser.option("scale", "F", "auto",
                "resize both images by F before matching (INTER_AREA when shrinking); auto: the scale the model\n"
                "was trained at (the shipped flow model's 0.25), else 1");
}

double scale_from_options(const cli::ArgParser& parser, const model::Model& model) {
  if (parser.get("scale") == "auto") return model::training_record(model).scale.value_or(1.0);
  const double scale = parser.get_double("scale");
  if (!(scale > 0.0)) throw cli::UsageError(parser.command() + ": --scale must be positive (or auto)");
  return scale;
}

int run_match_command(const cli::ArgParser& parser, Task task, const OutputFiles& files,
                      const Regularisation& regularisation, const std::function<void(const MatchedPair&)>& after) {
  const std::string mode = datasets::task_name(task);
  const std::string model_path = required_option(parser, mode, "model", "FILE");
  const std::string out_dir = required_option(parser, mode, "out", "DIR");
  model::Model model = model::load_model(model_path);
  const MatchSpec spec = spec_from_options(parser, task, model);
  const double scale = scale_from_options(parser, model);
  const std::string left_path = parser.positional_value(0), right_path = parser.positional_value(1);
  const PathChoice path = choose_and_announce_path(path_request_from_options(parser), mode);
  const MatcherOptions options = matcher_options(path);

  StageClock clock;
  std::printf("%s: %s %s\n", mode.c_str(), left_path.c_str(), right_path.c_str());
  cv::Mat left = io::read_colour(left_path), right = io::read_colour(right_path);
  if (left.size() != right.size())
    throw std::runtime_error(left_path + " is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) + " but " +
                             right_path + " is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  const cv::Size full_size = left.size();
  MatchFrames frames = frames_for_matching(left, right, scale);
  left = frames.first;
  right = frames.second;
  if (left.size() != full_size) std::printf("  scaled to %dx%d\n", left.cols, left.rows);
  if (scale != 1.0 && parser.get("scale") == "auto") std::printf("  scale %g, the model's training scale\n", scale);
  const Matcher matcher(std::move(model), options);
  check_candidates_fit(spec.candidates, left.cols, left.rows);  // as a batch does (a bad pair there)
  if (matcher.context()) std::printf("  device: %s\n", matcher.context()->info().describe().c_str());
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error || !fs::is_directory(out_dir)) throw std::runtime_error(out_dir + ": cannot create the output folder: " + error.message());
  clock.lap("read");

  const bool terminal = isatty(fileno(stdout)) != 0;
  MatchTimings timings;
  std::vector<float> cost = matcher.cost_volume(
      left, right, spec.candidates,
      [&](int, int row_end) {
        if (!terminal) return;
        std::printf("\r  volume: %d/%d rows", row_end, left.rows);
        std::fflush(stdout);
      },
      &timings);
  if (terminal) std::printf("\n");
  std::printf("  %-10s %9.1f ms\n  %-10s %9.1f ms\n", "features", timings.features_ms, "volume", timings.volume_ms);
  clock.restart();
  MatchResult result =
      derive_match_result(spec, std::move(cost), left, right, regularisation, matcher.context(), frames.as_read);
  result.timings = timings;
  // Winner-take-all, validity and, where asked for, the mean field, SGM and flow's refinement.
  clock.lap(regularisation.crf || regularisation.sgm || regularisation.refine ? "decisions" : "wta");
  write_pair_outputs(out_dir, result, files,
                     {left_path, right_path, model_path, model::model_hash(matcher.model()), options.path, path.reason,
                      scale});
  clock.lap("outputs");
  std::printf("%s: %s; outputs in %s\n", mode.c_str(), result.summary().c_str(), out_dir.c_str());
  if (after) after({left, right, full_size, left_path, out_dir, result});
  return 0;
}

}  // namespace matchboost::tools
