#include "tools/mode_option.hpp"

#include <optional>
#include <string>

namespace matchboost::tools {

datasets::Task task_from_mode_option(const cli::ArgParser& parser) {
  const std::string& mode = parser.get("mode");
  if (const std::optional<datasets::Task> task = datasets::task_named(mode)) return *task;
  throw cli::UsageError(parser.command() + ": --mode is stereo, flow or change, got '" + mode + "'");
}

}  // namespace matchboost::tools
