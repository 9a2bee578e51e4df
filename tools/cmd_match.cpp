// `matchboost stereo`, `flow` and `change`: the classifier's cost volume over every
// pixel and candidate, and what each problem derives from it (see README "Outputs").

#include "host/datasets/readers.hpp"
#include "host/datasets/scaling.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/disparity.hpp"
#include "host/io/flo.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/pfm.hpp"
#include "host/io/png_bytes.hpp"
#include "host/io/preview.hpp"
#include "host/matcher.hpp"
#include "host/volume_decisions.hpp"
#include "tools/commands.hpp"
#include "tools/crf_options.hpp"
#include "tools/matching.hpp"
#include "tools/stereo_scoring.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

namespace matchboost::tools {

namespace {

namespace fs = std::filesystem;

std::string in(const MatchResult& r, const char* name) { return (fs::path(r.out_dir) / name).string(); }

// The accuracy rows of `stereo --truth`: the truth is at the inputs' full size and is
// resized with them (nearest known pixel, disparities times the width ratio).
void score_against_truth(const MatchResult& r, const StereoVolume& volume, const cv::Mat& truth_full,
                         const std::string& truth_path, int d_max) {
  const std::string left_path = r.left_path;
  if (truth_full.size() != r.full_size)
    throw std::runtime_error(truth_path + ": is " + std::to_string(truth_full.cols) + "x" + std::to_string(truth_full.rows) +
                             " but the images are " + std::to_string(r.full_size.width) + "x" +
                             std::to_string(r.full_size.height));
  const cv::Mat truth = datasets::scale_disparity(truth_full, r.left.size());
  std::printf("\naccuracy against %s (%dx%d; bad-N: |d - d_gt| > N px; holes filled as the KITTI devkit does):\n",
              truth_path.c_str(), truth.cols, truth.rows);
  ScoreTable table("stereo", stereo_score_columns());
  table.print_header();
  const std::string pair = fs::path(left_path).stem().string();
  add_model_rows(table, pair, volume, truth, cv::Mat(), -1.0);
  add_stereo_baseline_rows(table, pair, r.left, r.right, std::max(d_max, 0), truth, cv::Mat());
}

}  // namespace

int run_stereo(std::span<char* const> args) {
  cli::ArgParser parser("stereo",
                        "Stereo matching: the cost of every left pixel x against right pixel x - d for d in\n"
                        "[min, max], then the winner-take-all disparity (sub-pixel) and the inverse-matching\n"
                        "validity mask. Writes cost.npy (H, W, D), cost.json, disparity.pfm, disparity.png\n"
                        "(KITTI 16-bit, d * 256), valid.png and preview.png; with --crf also disparity_crf.pfm,\n"
                        "confidence.png (255 x (1 - entropy of the marginals / log D)) and preview_crf.png.");
  add_matching_options(parser);
  parser.option("min-disparity", "D", "0", "smallest disparity (may be negative)");
  parser.option("max-disparity", "D", "63", "largest disparity (at the --scale size)");
  parser.option("truth", "FILE", "", "ground-truth disparity PNG (8 or 16 bit, 0 unknown): print bad-pixel rates of the\n"
                "model, StereoSGBM and StereoBM against it");
  parser.option("truth-scale", "K", "1", "disparity = --truth value / K, in pixels of the full-size images");
  add_crf_options(parser);
  if (!parser.parse(args, std::cout)) return 0;
  const int d_min = parser.get_int("min-disparity");
  const int d_max = parser.get_int("max-disparity");
  const bool crf = crf_enabled(parser);
  const CrfParams crf_settings = crf_params(parser);
  if (d_max < d_min) throw cli::UsageError("stereo: --max-disparity is below --min-disparity");
  const double truth_scale = parser.get_double("truth-scale");
  if (truth_scale <= 0.0) throw cli::UsageError("stereo: --truth-scale must be positive");
  // Read before the (long) matching, so that a bad file fails at once.
  const std::string truth_path = parser.get("truth");
  const cv::Mat truth_full = truth_path.empty() ? cv::Mat() : datasets::read_grey_disparity(truth_path, truth_scale);

  MatchRequest request{"stereo", {}, {static_cast<std::size_t>(d_max - d_min + 1)},
                       "\"min_disparity\":" + std::to_string(d_min) + ",\"max_disparity\":" + std::to_string(d_max)};
  request.candidates = stereo_candidates(d_min, d_max);
  const MatchResult r = run_matching(parser, request);

  const StereoVolume volume{r.width, r.height, d_max - d_min + 1, d_min, r.cost};
  const cv::Mat disparity = winner_take_all(volume), valid = inverse_match_valid(volume);
  io::write_pfm(in(r, "disparity.pfm"), disparity);
  cv::Mat kitti = disparity.clone();
  kitti.setTo(std::numeric_limits<float>::quiet_NaN(), valid == 0);  // KITTI: 0 = invalid
  io::write_kitti_disparity(in(r, "disparity.png"), kitti);
  io::write_png(in(r, "valid.png"), valid);
  io::write_png(in(r, "preview.png"),
                io::colourise_disparity(disparity, static_cast<float>(d_min), static_cast<float>(d_max)));
  std::printf("stereo: %.1f%% of pixels pass inverse matching; outputs in %s\n",
              100.0 * cv::countNonZero(valid) / static_cast<double>(valid.total()), r.out_dir.c_str());
  if (crf) {
    // The evaluation path's device (--cpu / --fast-cpu: none, the CPU reference).
    const StereoCrfResult regularised = regularise_stereo(volume, r.left, valid, crf_settings, r.matcher->context());
    write_stereo_crf_outputs(r.out_dir, regularised, d_min, d_max);
    const MeanFieldResult& mf = regularised.mean_field;
    double total_ms = 0.0;
    for (const double ms : mf.iteration_ms) total_ms += ms;
    std::printf("stereo CRF (%s): %d mean-field iterations, %.1f ms each, last marginal change %.2g; disparity_crf.pfm\n",
                r.matcher->context() ? "vulkan" : "CPU reference", mf.iterations, mf.iterations ? total_ms / mf.iterations : 0.0, mf.changes.empty() ? 0.0 : mf.changes.back());
  }
  if (!truth_full.empty()) score_against_truth(r, volume, truth_full, truth_path, d_max);
  return 0;
}

int run_flow(std::span<char* const> args) {
  cli::ArgParser parser("flow",
                        "Optical flow: the cost of every pixel x of the first frame against x + (fx, fy) of the\n"
                        "second, for fx, fy in [-range, range] in steps of the stride, then the winner-take-all\n"
                        "flow. Writes cost.npy (H, W, Dy, Dx), cost.json, flow.flo (Middlebury) and preview.png.");
  add_matching_options(parser);
  parser.option("flow-range", "R", "8", "largest flow component considered, pixels");
  parser.option("flow-stride", "S", "1", "spacing of the flow candidates, pixels");
  if (!parser.parse(args, std::cout)) return 0;
  const int range = parser.get_int("flow-range"), stride = parser.get_int("flow-stride");
  if (range < 0 || stride < 1) throw cli::UsageError("flow: --flow-range must be >= 0 and --flow-stride >= 1");

  const int steps = 2 * (range / stride) + 1, first = -(range / stride) * stride;
  MatchRequest request{"flow", {}, {static_cast<std::size_t>(steps), static_cast<std::size_t>(steps)},
                       "\"flow_range\":" + std::to_string(range) + ",\"flow_stride\":" + std::to_string(stride) +
                           ",\"flow_first\":" + std::to_string(first)};
  request.candidates = flow_candidates(range, stride);
  const MatchResult r = run_matching(parser, request);

  const cv::Mat flow = flow_winner_take_all(r.cost, r.width, r.height, request.candidates);
  io::write_flo(in(r, "flow.flo"), flow);
  io::write_png(in(r, "preview.png"), io::colourise_flow(flow, static_cast<float>(std::max(range, 1))));
  std::printf("flow: outputs in %s\n", r.out_dir.c_str());
  return 0;
}

int run_change(std::span<char* const> args) {
  cli::ArgParser parser("change",
                        "Change detection: the classifier on every pixel and the same pixel of the second image.\n"
                        "Boosting's response approximates half the log-odds of a match, so the change\n"
                        "probability is 1 / (1 + exp(2 H)). Writes cost.npy (H, W), cost.json, change.png\n"
                        "(probability x 255) and preview.png.");
  add_matching_options(parser);
  if (!parser.parse(args, std::cout)) return 0;
  MatchRequest request{"change", {{0, 0}}, {}, "\"candidates\":1"};
  const MatchResult r = run_matching(parser, request);
  cv::Mat change;
  change_probability(r.cost, r.width, r.height).convertTo(change, CV_8UC1, 255.0);
  io::write_png(in(r, "change.png"), change);
  cv::Mat colour;
  cv::applyColorMap(change, colour, cv::COLORMAP_INFERNO);
  io::write_png(in(r, "preview.png"), colour);
  std::printf("change: outputs in %s\n", r.out_dir.c_str());
  return 0;
}

}  // namespace matchboost::tools
