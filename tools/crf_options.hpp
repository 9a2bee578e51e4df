#pragma once
// The CRF options of `matchboost stereo` (--crf and its parameters) and `bench`.

#include "kernels_ref/mean_field.hpp"
#include "tools/cli.hpp"

namespace matchboost::tools {

void add_crf_options(cli::ArgParser& parser);
// True for --crf, false for --no-crf or neither (the default for now: off until a
// trained model shows it helps); UsageError for both.
bool crf_enabled(const cli::ArgParser& parser);
// UsageError for non-positive widths or weights or a negative iteration count.
CrfParams crf_params(const cli::ArgParser& parser);

}  // namespace matchboost::tools
