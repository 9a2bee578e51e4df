// `matchboost bench`: throughput of each pipeline stage on the CPU reference and the
// Vulkan device, measured in one run so the two compare as ratios on the same machine.

#include "host/codebook/codebook.hpp"
#include "host/io/image_file.hpp"
#include "host/io/json_writer.hpp"
#include "host/pipeline/compute_path.hpp"
#include "host/pipeline/stage_checks.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/vk/context.hpp"
#include "tools/bench_rows.hpp"
#include "tools/bench_stages.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/shipped_assets.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>

namespace matchboost::tools {

namespace {

// The top-left crop of an image of size `whole` that a WxH option asks for: each side
// at most the image's, 0 for the whole side.
cv::Rect crop_option(const cli::ArgParser& parser, const std::string& name, cv::Size whole) {
  int width = 0, height = 0;
  if (std::sscanf(parser.get(name).c_str(), "%dx%d", &width, &height) != 2 || width < 0 || height < 0)
    throw cli::UsageError("bench: --" + name + " expects WxH, got '" + parser.get(name) + "'");
  const auto side = [](int asked, int image) { return asked == 0 ? image : std::min(asked, image); };
  return {0, 0, side(width, whole.width), side(height, whole.height)};
}

// The compute paths a comma-separated option names, at least one.
std::vector<ComputePath> paths_option(const cli::ArgParser& parser, const std::string& name) {
  std::vector<ComputePath> paths;
  for (const std::string& path_name : cli::split_commas(parser.get(name))) {
    const std::optional<ComputePath> path = compute_path_named(path_name);
    if (!path) throw cli::UsageError("bench: --" + name + ": unknown path '" + path_name + "' (reference, cpu, vulkan)");
    paths.push_back(*path);
  }
  if (paths.empty()) throw cli::UsageError("bench: --" + name + " names no path");
  return paths;
}

}  // namespace

int run_bench(std::span<char* const> args) {
  cli::ArgParser parser("bench",
                        "Measure the pipeline's stages on the CPU reference and the Vulkan device in one run:\n"
                        "  integral  integral images of both images of the pair, on stand-in channels (channel c\n"
                        "            holds colour component c mod 3), median of --repeat runs;\n"
                        "  features  the representation stack of the left image: texton, sift, ltp, selfsim\n"
                        "            descriptors (CPU on both paths), soft assignment ('assign') and the five\n"
                        "            integral-image sets ('integral'), one run per path;\n"
                        "  costvolume  the stereo cost volume of a --cv-crop of the pair with a random model of\n"
                        "            --cv-stumps stumps over --cv-disparities disparities (stump evaluations/s);\n"
                        "  crf       mean-field iterations of the stereo CRF on the --cv-crop with an absolute-\n"
                        "            difference volume of --crf-labels disparities, without and with planarity\n"
                        "            (ms per iteration, pixel-labels/s; the plane fit runs on the CPU on both paths),\n"
                        "            and the flow CRF over the (2 --crf-flow-range + 1)^2 vectors on --crf-flow-crop;\n"
                        "  endtoend  a stereo pair as `matchboost stereo` computes it, on the --cv-crop: both\n"
                        "            representation stacks, the cost volume (--cv-disparities, --cv-stumps) and\n"
                        "            the winner-take-all disparity, through the reference, fast CPU and Vulkan paths;\n"
                        "  sgm       semi-global matching of the --cv-crop's census cost over --sgm-disparities:\n"
                        "            the aggregation on the reference, the fast CPU path and Vulkan (8-path updates/s),\n"
                        "            and the whole census + SGM chain beside OpenCV's StereoSGBM on the same pair;\n"
                        "  flow_endtoend  optical flow as `matchboost flow` computes it, from the frames to the flow\n"
                        "            refined to their size, per stage: resizing to --flow-scale, features, the volume\n"
                        "            with --flow-model over --flow-range, census fusion, SGM over the candidate grid,\n"
                        "            the winner-take-all and inverse matching (--flow-crf: the CRF), the refinement,\n"
                        "            DIS and the fusion with it; on --flow-paths.\n"
                        "Every device result is checked against the reference. The default pair is the full-size\n"
                        "Middlebury Aloe pair from Debian's opencv-doc (a bundle carries a copy).");
  parser.option("left", "PATH", demo_image("aloeL.jpg"), "left image");
  parser.option("right", "PATH", demo_image("aloeR.jpg"), "right image");
  parser.option("stages", "LIST", "integral,features,costvolume,endtoend",
                "comma-separated stages to run (integral, features, costvolume, crf, endtoend, sgm, flow_endtoend)");
  parser.option("channels", "N", "17", "integral: full-resolution channels (the paper's 17 average features)");
  parser.option("grid-channels", "N", "512", "integral: channels on the cell grid (one 512-word bag of words)");
  parser.option("cell", "K", "4", "integral: cell size of the grid variant (the paper: 4x4)");
  parser.option("repeat", "N", "3", "integral, sgm: timed repetitions (sgm: after one untimed run); the median is reported");
  parser.option("codebooks", "FILE", shipped_codebook_file(), "features: vocabularies (see `matchboost codebooks`)");
  parser.option("words", "N", "16",
                "features, costvolume: use each codebook's first N words; 0 = all (the paper's 512: slow on lavapipe)");
  parser.option("cv-crop", "WxH", "450x375", "costvolume, crf, endtoend: top-left crop of the pair (0x0 = whole images)");
  parser.option("cv-disparities", "D", "16", "costvolume, endtoend: disparities 0 .. D-1");
  parser.option("cv-stumps", "M", "100", "costvolume, endtoend: stumps of the random model (the paper: 5000)");
  parser.option("cv-reference-rows", "N", "0",
                "costvolume: time the reference on the first N rows only (0 = the whole crop; the 'vs ref' ratios are per pixel)");
  parser.option("endtoend-paths", "LIST", "reference,cpu,vulkan",
                "endtoend: the paths to run (without the reference, the fast CPU path is not compared with it)");
  parser.option("sgm-disparities", "D", "128", "sgm: disparities 0 .. D-1 (KITTI's customary 128)");
  parser.option("crf-labels", "L", "64", "crf: disparities (labels)");
  parser.option("crf-iterations", "N", "3", "crf: timed mean-field iterations; the median is reported");
  parser.option("crf-flow-range", "R", "12", "crf: flow vectors up to R pixels a component (the shipped flow model's); 0: no flow row");
  parser.option("crf-flow-crop", "WxH", "256x109", "crf: top-left crop for the flow CRF (a quarter-size Sintel frame; 0x0 = whole images)");
  parser.option("flow-first", "PATH", "", "flow_endtoend: frame t (default: --left resized to a Sintel frame's 1024 x 436)");
  parser.option("flow-second", "PATH", "", "flow_endtoend: frame t+1 (default: --right resized alike)");
  parser.option("flow-model", "FILE", shipped_asset("flow-chairs-sintel-quarter.mbmodel"), "flow_endtoend: the flow model");
  parser.option("flow-scale", "F", "0.25", "flow_endtoend: the matching scale (the shipped model's)");
  parser.option("flow-range", "R", "12", "flow_endtoend: the flow range at the matching scale (the shipped model's)");
  parser.flag("flow-crf", "flow_endtoend: with the CRF over the candidate vectors");
  parser.option("flow-paths", "LIST", "cpu", "flow_endtoend: the paths to run (cpu, vulkan, reference)");
  cli::add_device_option(parser);
  parser.flag("json", "print JSON Lines (one object per stage and path) instead of the table");
  parser.flag("validation", "enable the Vulkan validation layer; any message is an error");
  if (!parser.parse(args, std::cout)) return 0;

  IntegralBenchOptions integral;
  integral.channels = parser.get_int("channels");
  integral.grid_channels = parser.get_int("grid-channels");
  integral.cell = parser.get_int("cell");
  integral.repeat = parser.get_int("repeat");
  if (integral.channels < 1 || integral.grid_channels < 1 || integral.cell < 1 || integral.repeat < 1)
    throw cli::UsageError("bench: --channels, --grid-channels, --cell and --repeat must be positive");
  bool run_integral = false, run_features = false, run_cost_volume = false, run_crf = false, run_end_to_end = false,
       run_sgm = false, run_flow = false;
  for (const std::string& stage : cli::split_commas(parser.get("stages"))) {
    if (stage == "integral") run_integral = true;
    else if (stage == "features") run_features = true;
    else if (stage == "costvolume") run_cost_volume = true;
    else if (stage == "crf") run_crf = true;
    else if (stage == "endtoend") run_end_to_end = true;
    else if (stage == "sgm") run_sgm = true;
    else if (stage == "flow_endtoend") run_flow = true;
    else if (!stage.empty())
      throw cli::UsageError("bench: unknown stage '" + stage +
                            "' (integral, features, costvolume, crf, endtoend, sgm, flow_endtoend)");
  }

  const cv::Mat left = io::read_colour(parser.get("left")), right = io::read_colour(parser.get("right"));
  if (left.size() != right.size())
    throw std::runtime_error(parser.get("left") + " and " + parser.get("right") + " differ in size");
  const StackConfig config =
      run_features || run_cost_volume || run_end_to_end ? vocabularies_cut_to(parser.get("codebooks"), parser.get_int("words"), "bench") : StackConfig{};
  CostVolumeBenchOptions cost_volume;
  cost_volume.disparities = parser.get_int("cv-disparities");
  cost_volume.stumps = parser.get_int("cv-stumps");
  cost_volume.reference_rows = parser.get_int("cv-reference-rows");
  const cv::Rect crop = crop_option(parser, "cv-crop", left.size());
  CrfBenchOptions crf;
  crf.labels = parser.get_int("crf-labels");
  crf.iterations = parser.get_int("crf-iterations");
  crf.flow_range = parser.get_int("crf-flow-range");
  crf.flow_size = crop_option(parser, "crf-flow-crop", crop.size()).size();
  if (crf.labels < 1 || crf.iterations < 1) throw cli::UsageError("bench: --crf-labels and --crf-iterations must be positive");
  if (crf.flow_range < 0) throw cli::UsageError("bench: --crf-flow-range must not be negative");
  if (cost_volume.disparities < 1 || cost_volume.stumps < 0)
    throw cli::UsageError("bench: --cv-disparities must be positive and --cv-stumps not negative");
  if (cost_volume.reference_rows < 0) throw cli::UsageError("bench: --cv-reference-rows must not be negative");

  vk::Context context({parser.get("device"), parser.is_set("validation")});
  if (!parser.is_set("json"))
    std::printf("device: %s\nimages: %d x %d\n\n", context.info().describe().c_str(), left.cols, left.rows);
  std::vector<BenchRow> rows;
  if (run_integral)
    for (BenchRow& row : bench_integral_images(context, left, right, integral)) rows.push_back(std::move(row));
  if (run_features)
    for (BenchRow& row : bench_representation_stack(context, left, config)) rows.push_back(std::move(row));
  if (run_cost_volume)
    for (BenchRow& row : bench_cost_volume(context, left(crop).clone(), right(crop).clone(), config, cost_volume))
      rows.push_back(std::move(row));
  if (run_crf)
    for (BenchRow& row : bench_crf(context, left(crop).clone(), right(crop).clone(), crf)) rows.push_back(std::move(row));
  if (run_end_to_end) {
    EndToEndBenchOptions end_to_end{cost_volume.disparities, cost_volume.stumps, parser.get("device"),
                                    parser.is_set("validation")};
    end_to_end.paths = paths_option(parser, "endtoend-paths");
    for (BenchRow& row : bench_end_to_end(left(crop).clone(), right(crop).clone(), config, end_to_end))
      rows.push_back(std::move(row));
  }
  if (run_sgm) {
    const int disparities = parser.get_int("sgm-disparities");
    if (disparities < 1) throw cli::UsageError("bench: --sgm-disparities must be positive");
    for (BenchRow& row : bench_sgm(context, left(crop).clone(), right(crop).clone(), disparities, parser.get_int("repeat")))
      rows.push_back(std::move(row));
  }
  if (run_flow) {
    FlowEndToEndBenchOptions flow;
    flow.model_path = parser.get("flow-model");
    flow.scale = parser.get_double("flow-scale");
    flow.flow_range = parser.get_int("flow-range");
    flow.crf = parser.is_set("flow-crf");
    flow.device = parser.get("device");
    flow.validation = parser.is_set("validation");
    flow.paths = paths_option(parser, "flow-paths");
    if (!(flow.scale > 0.0 && flow.scale <= 1.0) || flow.flow_range < 0)
      throw cli::UsageError("bench: --flow-scale must lie in (0, 1] and --flow-range must not be negative");
    if (parser.get("flow-first").empty() != parser.get("flow-second").empty())
      throw cli::UsageError("bench: --flow-first and --flow-second go together");
    cv::Mat first, second;
    if (parser.get("flow-first").empty()) {
      const cv::Size sintel(1024, 436);
      cv::resize(left, first, sintel, 0, 0, cv::INTER_AREA);
      cv::resize(right, second, sintel, 0, 0, cv::INTER_AREA);
    } else {
      first = io::read_colour(parser.get("flow-first"));
      second = io::read_colour(parser.get("flow-second"));
      if (first.size() != second.size())
        throw std::runtime_error(parser.get("flow-first") + " and " + parser.get("flow-second") + " differ in size");
    }
    for (BenchRow& row : bench_flow_end_to_end(first, second, flow)) rows.push_back(std::move(row));
  }
  if (const auto messages = context.take_validation_messages(); !messages.empty())
    throw std::runtime_error(std::to_string(messages.size()) + " Vulkan validation message(s); first: " + messages.front());

  if (parser.is_set("json")) {
    // JSON Lines: one object per (stage, path), each self-contained.
    JsonObject common;
    common.add("device", context.info().name).add("device_type", context.info().type);
    common.add("left", parser.get("left")).add("right", parser.get("right")).add("image_width", left.cols);
    common.add("image_height", left.rows).add("checked_against_reference", true);
    const std::string members = common.str().substr(1, common.str().size() - 2);
    for (const BenchRow& row : rows) std::cout << row_json(row, members) << '\n';
  } else {
    print_rows(rows);
    std::printf("\nreference: kernels_ref/ (single-threaded integral images; soft assignment and stumps use\n"
                "all cores); cpu: a CPU-only stage or the fast CPU path; vulkan: wall time on the device\n"
                "including staging copies and transfers; vulkan_kernels: GPU timestamps of the kernels.\n");
  }
  return 0;
}

}  // namespace matchboost::tools
