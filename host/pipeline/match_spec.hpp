#pragma once
// A matching problem: its mode, its candidates, and how the volume's shape and sidecar
// describe them.
#include "host/datasets/task.hpp"
#include "kernels_ref/stumps.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace matchboost {

using datasets::Task;

struct MatchSpec {
  Task task = Task::stereo;
  std::vector<CandidateOffset> candidates;
  std::vector<std::size_t> volume_shape;   // after (H, W): (D) or (Dy, Dx) or ()
  std::string candidate_json;              // the candidate range, as JSON members
  int d_min = 0, d_max = 0;                // stereo
  int flow_range = 0;                      // flow
};

// std::invalid_argument for an empty or inverted range (the commands check first).
MatchSpec stereo_spec(int d_min, int d_max);
MatchSpec flow_spec(int range, int stride);
MatchSpec change_spec();

}  // namespace matchboost
