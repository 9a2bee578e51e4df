#pragma once
// The CRF options of `matchboost stereo`, `flow`, `batch` and `eval` (--crf and its parameters).

#include "kernels_ref/mean_field.hpp"
#include "tools/cli.hpp"

#include <optional>
#include <string>

namespace matchboost::tools {

// `on_by_default`: whether the command regularises without --crf (stereo does; batch and
// eval, whose users ask for the raw volume or the unary scores first, do not).
// `outputs`: the files the CRF adds, for --crf's help.
void add_crf_options(cli::ArgParser& parser, bool on_by_default,
                     const std::string& outputs = "disparity_crf.pfm, confidence.png, preview_crf.png");
// --crf: true, --no-crf: false, neither: on_by_default; UsageError for both.
bool crf_enabled(const cli::ArgParser& parser, bool on_by_default);
// --crf-lrc; UsageError when it is set but the CRF is off.
bool crf_left_right_check(const cli::ArgParser& parser, bool crf_on);
// UsageError for non-positive widths or weights or a negative iteration count.
// --crf-weight auto takes the weight chosen for `mode` ("stereo" or "flow").
CrfParams crf_params(const cli::ArgParser& parser, const std::string& mode);
// Flow's CRF (off by default): its parameters with --crf, none without; UsageError for
// planarity or --crf-lrc, which are for stereo.
std::optional<CrfParams> flow_crf_params(const cli::ArgParser& parser);

// The CRF of a command that regularises only with --crf (batch, eval) in `mode`: stereo's
// parameters and left-right check, flow's (above); UsageError "<command>: --crf is for
// --mode stereo or flow" for another mode.
struct CrfSelection {
  std::optional<CrfParams> params;
  bool left_right_check = false;
};
CrfSelection crf_on_request(const cli::ArgParser& parser, const std::string& mode);

}  // namespace matchboost::tools
