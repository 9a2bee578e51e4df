#pragma once
// The --mode stereo|flow|change option of the commands that take any task (train, eval, batch).

#include "host/datasets/dataset.hpp"
#include "tools/cli.hpp"

namespace matchboost::tools {

// The task --mode names; UsageError, naming the command, for anything else.
datasets::Task task_from_mode_option(const cli::ArgParser& parser);

}  // namespace matchboost::tools
