#pragma once
// The three problems matchboost solves: what a command's --mode names, what a dataset's
// ground truth is, what a model was trained for.
#include <optional>
#include <string_view>

namespace matchboost::datasets {

enum class Task { stereo, flow, change };

const char* task_name(Task task);  // "stereo", "flow", "change"
// The task a command's --mode names; nullopt for any other.
std::optional<Task> task_named(std::string_view mode);

}  // namespace matchboost::datasets
