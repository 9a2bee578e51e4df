#pragma once
// Sub-pixel refinement of a winner-take-all answer along one candidate axis, shared by
// stereo (host/pipeline/disparity.hpp) and flow (host/pipeline/volume_decisions.hpp).

#include <cmath>

namespace matchboost {

// The vertex of the parabola through the costs (-1, before), (0, at), (1, after), as an
// offset from the winner in candidate steps: within ±0.5 when `at` is the least of the
// three. 0 when a neighbour's cost is not finite or the parabola is not convex.
inline float parabola_vertex_offset(float before, float at, float after) {
  const float curvature = before - 2.0f * at + after;
  if (!std::isfinite(before) || !std::isfinite(after) || !(curvature > 0.0f)) return 0.0f;
  return 0.5f * (before - after) / curvature;
}

}  // namespace matchboost
