// `matchboost stereo`, `flow` and `change`: the classifier's cost volume over every
// pixel and candidate, and what each problem derives from it (see README "Outputs").

#include "host/datasets/readers.hpp"
#include "host/datasets/scaling.hpp"
#include "tools/commands.hpp"
#include "tools/regularisation_options.hpp"
#include "tools/matching.hpp"
#include "tools/stereo_scoring.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace matchboost::tools {

namespace {

void add_pair_options(cli::ArgParser& parser) {
  parser.positional("LEFT", "first image (stereo: left; flow: frame t; change: before)");
  parser.positional("RIGHT", "second image (stereo: right; flow: frame t+1; change: after)");
  add_model_and_output_options(parser);
  add_scale_option(parser);
  add_path_options(parser);
}

// The accuracy rows of `stereo --truth`: the truth is at the inputs' full size and is
// resized with them (nearest known pixel, disparities times the width ratio).
void score_against_truth(const MatchedPair& r, const MatchSpec& spec, const cv::Mat& truth_full,
                         const std::string& truth_path) {
  if (truth_full.size() != r.full_size)
    throw std::runtime_error(truth_path + ": is " + std::to_string(truth_full.cols) + "x" + std::to_string(truth_full.rows) +
                             " but the images are " + std::to_string(r.full_size.width) + "x" +
                             std::to_string(r.full_size.height));
  const evaluation::StereoTruth truth{datasets::scale_disparity(truth_full, r.first.size()), {}, {}};
  std::printf("\naccuracy against %s (%dx%d; bad-N: |d - d_gt| > N px; holes filled as the KITTI devkit does):\n",
              truth_path.c_str(), truth.disparity.cols, truth.disparity.rows);
  ScoreTable table("stereo", stereo_score_columns(/*masked_regions=*/false));  // one image, no masks
  table.print_header();
  const std::string pair = std::filesystem::path(r.first_path).stem().string();
  const StereoVolume volume{r.first.cols, r.first.rows, spec.d_max - spec.d_min + 1, spec.d_min, r.result.cost};
  add_model_rows(table, pair, volume, truth, -1.0);
  // The regularised disparities as disparity_sgm.pfm and disparity_crf*.pfm hold them (PFM
  // keeps float32 exactly).
  if (!r.result.sgm_disparity.empty()) add_disparity_row(table, pair, "model_sgm", r.result.sgm_disparity, truth, -1.0);
  if (const auto& crf = r.result.crf) {
    add_disparity_row(table, pair, "model_crf", crf->disparity, truth, -1.0);
    if (!crf->left_right_checked.empty()) add_disparity_row(table, pair, "model_crf_lrc", crf->left_right_checked, truth, -1.0);
  }
  add_stereo_baseline_rows(table, pair, r.first, r.second, std::max(spec.d_max, 0), truth);
}

}  // namespace

int run_stereo(std::span<char* const> args) {
  cli::ArgParser parser("stereo",
                        "Stereo matching: the cost of every left pixel x against right pixel x - d for d in\n"
                        "[min, max], then the winner-take-all disparity (sub-pixel) and the inverse-matching\n"
                        "validity mask. Writes cost.npy (H, W, D), cost.json, disparity.pfm, disparity.png\n"
                        "(KITTI 16-bit, d * 256), valid.png and preview.png; regularised by the CRF (the default;\n"
                        "--no-crf for the unary alone) also disparity_crf.pfm, confidence.png (255 x (1 - entropy\n"
                        "of the marginals / log D)) and preview_crf.png.");
  add_pair_options(parser);
  add_stereo_range_options(parser);
  parser.option("truth", "FILE", "", "ground-truth disparity PNG (8 or 16 bit, 0 unknown): print bad-pixel rates of the\n"
                "model, StereoSGBM and StereoBM against it");
  parser.option("truth-scale", "K", "1", "disparity = --truth value / K, in pixels of the full-size images");
  add_regularisation_options(parser, Task::stereo);
  if (!parser.parse(args, std::cout)) return 0;
  const OutputFiles files = output_files_from_options(parser);
  const Regularisation regularisation = regularisation_from_options(parser, Task::stereo);
  const double truth_scale = parser.get_double("truth-scale");
  if (!(truth_scale > 0.0)) throw cli::UsageError("stereo: --truth-scale must be positive");
  // Read before the (long) matching, so that a bad file fails at once.
  const std::string truth_path = parser.get("truth");
  const cv::Mat truth_full = truth_path.empty() ? cv::Mat() : datasets::read_grey_disparity(truth_path, truth_scale);
  return run_match_command(parser, Task::stereo, files, regularisation, [&](const MatchedPair& r) {
    if (!truth_full.empty()) score_against_truth(r, r.result.spec, truth_full, truth_path);
  });
}

int run_flow(std::span<char* const> args) {
  cli::ArgParser parser("flow",
                        "Optical flow: the cost of every pixel x of the first frame against x + (fx, fy) of the\n"
                        "second, for fx, fy in [-range, range] in steps of the stride at the --scale size (by\n"
                        "default the model's own: the shipped flow model's quarter size and range 12), fused with\n"
                        "a census cost (--flow-fusion), then the winner-take-all flow, with --crf regularised over\n"
                        "the candidate vectors, then refined to the frames' full size (variational refinement,\n"
                        "coarse to fine) and fused there with OpenCV's DIS flow (--no-dis-fusion leaves that out).\n"
                        "Writes cost.npy (H, W, Dy, Dx), cost.json, flow.flo (Middlebury), flow.png (KITTI) and\n"
                        "preview.png at full size, the learned flow refined as flow_learned.flo, and the learned\n"
                        "flow at the --scale size: flow_coarse.flo, valid_coarse.png (255 where the second\n"
                        "frame's best match agrees within one step), preview_coarse.png (with --crf also\n"
                        "flow_crf_coarse.flo, preview_crf_coarse.png). --no-refine: only the learned flow, as\n"
                        "flow.flo, valid.png, preview.png (flow_crf.flo, preview_crf.png).");
  add_pair_options(parser);
  add_flow_range_options(parser);
  add_regularisation_options(parser, Task::flow);
  if (!parser.parse(args, std::cout)) return 0;
  const Regularisation regularisation = regularisation_from_options(parser, Task::flow);
  return run_match_command(parser, Task::flow, output_files_from_options(parser), regularisation);
}

int run_change(std::span<char* const> args) {
  cli::ArgParser parser("change",
                        "Change detection: the classifier on every pixel and the same pixel of the second image.\n"
                        "Boosting's response approximates half the log-odds of a match, so the change\n"
                        "probability is 1 / (1 + exp(2 H)). Writes cost.npy (H, W), cost.json, change.png\n"
                        "(probability x 255), change_mask.png (255 where P > 0.5) and preview.png (that change in red\n"
                        "over the second image in grey); with --crf, the two-label CRF over the second image's\n"
                        "colours, also change_crf.png and change_crf_mask.png (the preview then shows them).");
  add_pair_options(parser);
  add_regularisation_options(parser, Task::change);
  if (!parser.parse(args, std::cout)) return 0;
  const Regularisation regularisation = regularisation_from_options(parser, Task::change);
  return run_match_command(parser, Task::change, output_files_from_options(parser), regularisation);
}

}  // namespace matchboost::tools
