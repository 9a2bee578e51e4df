#pragma once
// The options of pseudo-labelling pairs without ground truth (census + SGM, confidence,
// share kept), one set for `train --unlabelled` and `pseudo-labels`.

#include "host/training/pseudo_labels.hpp"
#include "tools/cli.hpp"

namespace matchboost::tools {

void add_pseudo_label_options(cli::ArgParser& parser);
// The parameters the options give for pairs read at `scale` (the largest disparity is
// given at the stored size); UsageError, naming the command, for values out of range.
training::PseudoLabelParams pseudo_label_params(const cli::ArgParser& parser, double scale);
// "census + SGM, pkr, top 50 %, d <= 191" for the record of what a model was trained on.
std::string pseudo_label_text(const training::PseudoLabelParams& params);

}  // namespace matchboost::tools
