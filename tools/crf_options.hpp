#pragma once
// The CRF options of `matchboost stereo` (--crf and its parameters) and `bench`.

#include "kernels_ref/mean_field.hpp"
#include "tools/cli.hpp"

namespace matchboost::tools {

// `on_by_default`: whether the command regularises without --crf (stereo does; batch and
// eval, whose users ask for the raw volume or the unary scores first, do not).
void add_crf_options(cli::ArgParser& parser, bool on_by_default);
// --crf: true, --no-crf: false, neither: on_by_default; UsageError for both.
bool crf_enabled(const cli::ArgParser& parser, bool on_by_default);
// --crf-lrc; UsageError when it is set but the CRF is off.
bool crf_left_right_check(const cli::ArgParser& parser, bool crf_on);
// UsageError for non-positive widths or weights or a negative iteration count.
CrfParams crf_params(const cli::ArgParser& parser);

}  // namespace matchboost::tools
