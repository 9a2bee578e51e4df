#include "host/pipeline/match_spec.hpp"

#include "host/pipeline/matcher.hpp"

namespace matchboost {

MatchSpec stereo_spec(int d_min, int d_max) {
  MatchSpec spec{Task::stereo, stereo_candidates(d_min, d_max), {static_cast<std::size_t>(d_max - d_min + 1)},
                 "\"min_disparity\":" + std::to_string(d_min) + ",\"max_disparity\":" + std::to_string(d_max)};
  spec.d_min = d_min;
  spec.d_max = d_max;
  return spec;
}

MatchSpec flow_spec(int range, int stride) {
  MatchSpec spec{Task::flow, flow_candidates(range, stride), {}, ""};
  const int steps = 2 * (range / stride) + 1, first = -(range / stride) * stride;
  spec.volume_shape = {static_cast<std::size_t>(steps), static_cast<std::size_t>(steps)};
  spec.candidate_json = "\"flow_range\":" + std::to_string(range) + ",\"flow_stride\":" + std::to_string(stride) +
                        ",\"flow_first\":" + std::to_string(first);
  spec.flow_range = range;
  return spec;
}

MatchSpec change_spec() { return {Task::change, change_candidates(), {}, "\"candidates\":1"}; }

}  // namespace matchboost
