#pragma once
// The regularisation options of `matchboost stereo`, `flow`, `batch` and `eval`: the CRF
// (--crf, --no-crf, its parameters) and, for stereo, the fused SGM (--sgm, --no-sgm, its
// penalties and fusion), read into the library's Regularisation. Each default is the
// library's: default_regularisation (what a mode gets), CrfParams (stereo's CRF),
// flow_crf_defaults (flow's weight) and FusedSgmParams.

#include "host/pipeline/match_pair.hpp"
#include "tools/cli.hpp"

#include <optional>

namespace matchboost::tools {

// `task`: the one task of the command, or none for a command of any (batch and eval
// take --mode), for the help texts; the SGM options unless it is flow.
void add_regularisation_options(cli::ArgParser& parser, std::optional<Task> task = std::nullopt);

// The regularisation the options ask for in `task`: --crf on, --no-crf off, neither the
// mode's default, and alike for --sgm and --no-sgm; the parameters are checked even when
// off. UsageError for --crf with --no-crf, non-positive widths or weights, a negative
// iteration count, the CRF on change, planes, --crf-lrc or --sgm outside stereo,
// --crf-lrc without the CRF, and SGM penalties or a fusion share out of range.
Regularisation regularisation_from_options(const cli::ArgParser& parser, Task task);

}  // namespace matchboost::tools
