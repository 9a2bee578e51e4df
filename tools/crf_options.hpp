#pragma once
// The CRF options of `matchboost stereo`, `flow`, `batch` and `eval` (--crf, --no-crf and
// the CRF's parameters), read into the library's Regularisation. Each default is the
// library's: default_regularisation (whether a mode is regularised), CrfParams (stereo's
// parameters) and flow_crf_defaults (flow's weight).

#include "host/pipeline/match_pair.hpp"
#include "tools/cli.hpp"

#include <optional>

namespace matchboost::tools {

// `task`: the one task of the command, or none for a command of any (batch and eval
// take --mode), for the help texts.
void add_crf_options(cli::ArgParser& parser, std::optional<Task> task = std::nullopt);

// The regularisation the options ask for in `task`: --crf on, --no-crf off, neither the
// mode's default; the parameters are checked even when the CRF is off. UsageError for
// --crf with --no-crf, non-positive widths or weights, a negative iteration count, the
// CRF on change, planes or --crf-lrc outside stereo, and --crf-lrc without the CRF.
Regularisation regularisation_from_options(const cli::ArgParser& parser, Task task);

}  // namespace matchboost::tools
