// `matchboost stereo`, `flow` and `change`: the classifier's cost volume over every
// pixel and candidate, and what each problem derives from it (see README "Outputs").

#include "tools/commands.hpp"
#include "tools/matching.hpp"

#include <iostream>

namespace matchboost::tools {

namespace {

void add_pair_options(cli::ArgParser& parser) {
  parser.positional("LEFT", "first image (stereo: left; flow: frame t; change: before)");
  parser.positional("RIGHT", "second image (stereo: right; flow: frame t+1; change: after)");
  add_model_and_output_options(parser);
  cli::add_device_option(parser);
}

}  // namespace

int run_stereo(std::span<char* const> args) {
  cli::ArgParser parser("stereo",
                        "Stereo matching: the cost of every left pixel x against right pixel x - d for d in\n"
                        "[min, max], then the winner-take-all disparity (sub-pixel) and the inverse-matching\n"
                        "validity mask. Writes cost.npy (H, W, D), cost.json, disparity.pfm, disparity.png\n"
                        "(KITTI 16-bit, d * 256), valid.png and preview.png.");
  add_pair_options(parser);
  add_stereo_range_options(parser);
  if (!parser.parse(args, std::cout)) return 0;
  return run_match_command(parser, spec_from_options(parser, "stereo"));
}

int run_flow(std::span<char* const> args) {
  cli::ArgParser parser("flow",
                        "Optical flow: the cost of every pixel x of the first frame against x + (fx, fy) of the\n"
                        "second, for fx, fy in [-range, range] in steps of the stride, then the winner-take-all\n"
                        "flow. Writes cost.npy (H, W, Dy, Dx), cost.json, flow.flo (Middlebury) and preview.png.");
  add_pair_options(parser);
  add_flow_range_options(parser);
  if (!parser.parse(args, std::cout)) return 0;
  return run_match_command(parser, spec_from_options(parser, "flow"));
}

int run_change(std::span<char* const> args) {
  cli::ArgParser parser("change",
                        "Change detection: the classifier on every pixel and the same pixel of the second image.\n"
                        "Boosting's response approximates half the log-odds of a match, so the change\n"
                        "probability is 1 / (1 + exp(2 H)). Writes cost.npy (H, W), cost.json, change.png\n"
                        "(probability x 255) and preview.png.");
  add_pair_options(parser);
  if (!parser.parse(args, std::cout)) return 0;
  return run_match_command(parser, spec_from_options(parser, "change"));
}

}  // namespace matchboost::tools
