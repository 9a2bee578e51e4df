#include "tools/crf_options.hpp"

namespace matchboost::tools {

namespace {

// Off: on the evaluation set the planes raised the regularised bad-2 rate (docs/models.md).
constexpr const char* kPlanarityDefault = "off";
// The commands' pairwise weights (--crf-weight auto), above CrfParams' 2. Stereo: chosen
// on the held-out Middlebury 2001 pair (bull) with the shipped stereo model, where bad-2
// fell from 2.7 % at 2 to 1.9 % at 8 and stayed there at 16 and 32, and confirmed on the
// training scenes. Flow: on the flow training pairs the end-point error fell with the
// weight up to 64 (docs/models.md).
constexpr int kStereoWeight = 8;
constexpr int kFlowWeight = 64;

float positive(const cli::ArgParser& parser, const std::string& name) {
  const double v = parser.get_double(name);
  if (!(v > 0.0)) throw cli::UsageError("--" + name + " must be positive, got " + parser.get(name));
  return static_cast<float>(v);
}

}  // namespace

void add_crf_options(cli::ArgParser& parser, bool on_by_default, const std::string& outputs) {
  const CrfParams d;
  parser.flag("crf", "regularise with the fully connected CRF (writes " + outputs + ")" +
                         (on_by_default ? " (the default)" : ""));
  parser.flag("no-crf", std::string("no regularisation") + (on_by_default ? "" : " (the default)"));
  parser.option("crf-sigma-app", "S", std::to_string(static_cast<int>(d.sigma_app)), "CRF colour kernel width, 8-bit units");
  parser.option("crf-sigma-loc", "S", std::to_string(static_cast<int>(d.sigma_loc)), "CRF spatial kernel width, pixels");
  parser.option("crf-sigma-pln", "S", std::to_string(static_cast<int>(d.sigma_pln)), "CRF label-compatibility (plane) width, disparities");
  parser.option("crf-weight", "W", "auto",
                "CRF pairwise weight, in unary energy units (unary = 2 x cost); auto: " + std::to_string(kStereoWeight) +
                    " for stereo, " + std::to_string(kFlowWeight) + " for flow");
  parser.option("crf-iterations", "N", std::to_string(d.iterations), "CRF mean-field iterations at most (stops earlier once marginals move < 1e-3)");
  parser.option("crf-planarity", "on|off", kPlanarityDefault,
                "CRF label compatibility around each pixel's RANSAC local plane (on) or around its own\n"
                "disparity (off: plain Gaussian compatibility); see docs/models.md for the measured effect");
  parser.flag("crf-lrc", "also regularise the right view and keep the CRF disparities its CRF confirms within 1 px\n"
                         "(left-right check; twice the CRF's time)");
}

bool crf_enabled(const cli::ArgParser& parser, bool on_by_default) {
  if (parser.is_set("crf") && parser.is_set("no-crf")) throw cli::UsageError("--crf and --no-crf exclude each other");
  return parser.is_set("crf") || (on_by_default && !parser.is_set("no-crf"));
}

bool crf_left_right_check(const cli::ArgParser& parser, bool crf_on) {
  if (parser.is_set("crf-lrc") && !crf_on) throw cli::UsageError("--crf-lrc checks the CRF's result: it needs the CRF on");
  return parser.is_set("crf-lrc");
}

std::optional<CrfParams> flow_crf_params(const cli::ArgParser& parser) {
  const CrfParams params = crf_params(parser, "flow");  // checked even when the CRF is off
  if (params.planarity) throw cli::UsageError("--crf-planarity on: local planes are for stereo disparities, not flow vectors");
  if (parser.is_set("crf-lrc")) throw cli::UsageError("--crf-lrc is a stereo check");
  if (!crf_enabled(parser, false)) return std::nullopt;
  return params;
}

CrfSelection crf_on_request(const cli::ArgParser& parser, const std::string& mode) {
  if (mode == "flow") return {flow_crf_params(parser), false};
  CrfSelection selection;
  const CrfParams params = crf_params(parser, mode);  // checked even when the CRF is off, as `stereo` does
  if (crf_enabled(parser, false)) {
    if (mode != "stereo") throw cli::UsageError(parser.command() + ": --crf is for --mode stereo or flow");
    selection.params = params;
  }
  selection.left_right_check = crf_left_right_check(parser, selection.params.has_value());
  return selection;
}

CrfParams crf_params(const cli::ArgParser& parser, const std::string& mode) {
  CrfParams p;
  const bool automatic = parser.get("crf-weight") == "auto";
  p.weight = automatic ? static_cast<float>(mode == "flow" ? kFlowWeight : kStereoWeight) : positive(parser, "crf-weight");
  p.sigma_app = positive(parser, "crf-sigma-app");
  p.sigma_loc = positive(parser, "crf-sigma-loc");
  p.sigma_pln = positive(parser, "crf-sigma-pln");
  p.iterations = parser.get_int("crf-iterations");
  if (p.iterations < 0) throw cli::UsageError("--crf-iterations must be >= 0");
  p.planarity = parser.get_choice("crf-planarity", {"off", "on"}) == 1;
  return p;
}

}  // namespace matchboost::tools
