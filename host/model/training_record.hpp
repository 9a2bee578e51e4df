#pragma once
// What a model's training_config says of how it was trained, where it says so: the task,
// the scale its images were resized by and, for flow, the range of its negatives. The
// commands take a model's scale and flow range as their defaults, so that a model
// trained at quarter size is matched at quarter size unless asked otherwise.
//
// training_config is the trainer's flat JSON (host/training/trainer.hpp): "task" and
// "flow_range" are members, the scale ends the "data" member's text ("... at scale 0.25",
// the training command's wording). A member that is missing or unreadable is nullopt: a
// hand-made or random model records nothing.
#include "host/datasets/task.hpp"
#include "host/model/model.hpp"

#include <optional>

namespace matchboost::model {

struct TrainingRecord {
  std::optional<datasets::Task> task;
  std::optional<double> scale;     // positive
  std::optional<int> flow_range;   // non-negative, in pixels at that scale
};

TrainingRecord training_record(const Model& model);

}  // namespace matchboost::model
