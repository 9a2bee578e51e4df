#include "tools/matching.hpp"

#include "host/datasets/scaling.hpp"
#include "host/matcher.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/npy.hpp"
#include "tools/image_input.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace matchboost::tools {

namespace {

namespace fs = std::filesystem;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class StageClock {
 public:
  void lap(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    std::printf("  %-10s %9.1f ms\n", stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

void add_matching_options(cli::ArgParser& parser) {
  parser.positional("LEFT", "first image (stereo: left; flow: frame t; change: before)");
  parser.positional("RIGHT", "second image (stereo: right; flow: frame t+1; change: after)");
  parser.option("model", "FILE", "", "classifier model (required; see assets/README.md)");
  parser.option("out", "DIR", "", "output folder, created if missing (required)");
  cli::add_device_option(parser);
  parser.option("scale", "F", "1", "resize both images by F before matching (INTER_AREA when shrinking); outputs at that size");
  parser.option("volume-dtype", "float32|float16", "float32", "element type of cost.npy");
  parser.flag("cpu", "evaluate on the CPU reference instead of the Vulkan device");
  parser.flag("fast-cpu", "evaluate on the fast CPU path (bit-identical to the reference)");
  parser.flag("no-volume", "do not write cost.npy (only the derived outputs)");
}

MatchResult run_matching(const cli::ArgParser& parser, const MatchRequest& request) {
  const std::string model_path = parser.get("model"), out_dir = parser.get("out");
  if (model_path.empty()) throw cli::UsageError(request.mode + ": --model FILE is required");
  if (out_dir.empty()) throw cli::UsageError(request.mode + ": --out DIR is required");
  const std::string dtype = parser.get("volume-dtype");
  if (dtype != "float32" && dtype != "float16")
    throw cli::UsageError(request.mode + ": --volume-dtype is float32 or float16, got '" + dtype + "'");
  if (parser.is_set("cpu") && parser.is_set("fast-cpu"))
    throw cli::UsageError(request.mode + ": --cpu and --fast-cpu exclude each other");
  const std::string left_path = parser.positional_value(0), right_path = parser.positional_value(1);

  StageClock clock;
  std::printf("%s: %s %s\n", request.mode.c_str(), left_path.c_str(), right_path.c_str());
  const double scale = parser.get_double("scale");
  if (scale <= 0.0) throw cli::UsageError(request.mode + ": --scale must be positive");
  cv::Mat left = read_colour(left_path), right = read_colour(right_path);
  if (left.size() != right.size())
    throw std::runtime_error(left_path + " is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) + " but " +
                             right_path + " is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  const cv::Size full_size = left.size();
  if (const cv::Size size = datasets::scaled_size(left.size(), scale); size != left.size()) {
    left = datasets::resize_image(left, size);
    right = datasets::resize_image(right, size);
    std::printf("  scaled to %dx%d\n", size.width, size.height);
  }
  MatcherOptions options;
  options.path = parser.is_set("fast-cpu") ? EvaluationPath::fast_cpu
                 : parser.is_set("cpu")    ? EvaluationPath::reference
                                           : EvaluationPath::vulkan;
  options.device = parser.get("device");
  const auto shared_matcher = std::make_shared<const Matcher>(model::load_model(model_path), options);
  const Matcher& matcher = *shared_matcher;
  if (matcher.context()) std::printf("  device: %s\n", matcher.context()->info().describe().c_str());
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error || !fs::is_directory(out_dir)) throw std::runtime_error(out_dir + ": cannot create the output folder: " + error.message());
  clock.lap("read");

  const bool terminal = isatty(fileno(stdout)) != 0;
  MatchTimings timings;
  MatchResult result{left.cols, left.rows, {}, out_dir, left, right, full_size, left_path, shared_matcher};
  result.cost = matcher.cost_volume(
      left, right, request.candidates,
      [&](int, int row_end) {
        if (!terminal) return;
        std::printf("\r  volume: %d/%d rows", row_end, left.rows);
        std::fflush(stdout);
      },
      &timings);
  if (terminal) std::printf("\n");
  std::printf("  %-10s %9.1f ms\n  %-10s %9.1f ms\n", "features", timings.features_ms, "volume", timings.volume_ms);

  std::vector<std::size_t> shape{static_cast<std::size_t>(left.rows), static_cast<std::size_t>(left.cols)};
  shape.insert(shape.end(), request.volume_shape.begin(), request.volume_shape.end());
  const bool write_volume = !parser.is_set("no-volume");
  if (write_volume) {
    io::NpyWriter npy((fs::path(out_dir) / "cost.npy").string(),
                      dtype == "float16" ? io::NpyDtype::float16 : io::NpyDtype::float32, shape);
    npy.append(result.cost);
    npy.commit();
  }
  const model::Model& model = matcher.model();
  std::string shape_json = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) shape_json += ',';
    shape_json += std::to_string(shape[i]);
  }
  shape_json += "]";
  const std::string sidecar = "{\"mode\":" + json_string(request.mode) + ",\"left\":" + json_string(left_path) +
                              ",\"right\":" + json_string(right_path) + ",\"scale\":" + json_number(scale) + ",\"model\":" + json_string(model_path) +
                              ",\"model_hash\":" + json_string(model::model_hash(model)) + "," + request.candidate_json +
                              ",\"shape\":" + shape_json + ",\"dtype\":" + json_string(dtype) +
                              ",\"volume_written\":" + (write_volume ? "true" : "false") +
                              ",\"path\":" + json_string(evaluation_path_name(options.path)) +
                              ",\"value\":\"cost = -H, the negated classifier response; lower is a better match; "
                              "NaN where the candidate leaves the second image\"}\n";
  io::write_file_atomically((fs::path(out_dir) / "cost.json").string(),
                            std::span(reinterpret_cast<const unsigned char*>(sidecar.data()), sidecar.size()));
  clock.lap("write");
  return result;
}

}  // namespace matchboost::tools
