#pragma once
// Evaluation of the boosted classifier over pixel-candidate pairs: the reference of
// shaders/stumps/stumps.comp. The per-stump rule (edge rule, threshold test) is
// shaders/include/stump.inc, shared by both.

#include "kernels_ref/box_sum.hpp"
#include "kernels_ref/integral.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// One stump as the kernels evaluate it: its rectangle, channel, threshold in integral
// units per grid element (theta times the representation's fixed-point unit),
// fixed-point a and b, and whether it tests the absolute difference.
struct StumpSpec {
  box::BoxRect rect{};
  std::uint32_t channel = 0;
  float threshold = 0.0f;
  std::int32_t a = 0;
  std::int32_t b = 0;
  bool absolute = false;
};

// A candidate's offset: x2 = x1 + (dx, dy). Stereo: (-d, 0); flow: (fx, fy); change: (0, 0).
struct CandidateOffset {
  std::int32_t dx = 0;
  std::int32_t dy = 0;
};

// The integral images of one representation of both images, on the grid of `cell`
// pixels (1: full resolution). Both must have the same shape.
struct RepresentationPair {
  const IntegralPlanes* image1 = nullptr;
  const IntegralPlanes* image2 = nullptr;
  int cell = 1;
};

// Adds sum over `stumps` of h(x1, x1 + offset) to acc[((y - row_begin) * width + x) *
// candidates + c] for rows [row_begin, row_end) of a width x height image. Candidates
// whose x2 falls outside the image are left unchanged (the caller marks them invalid).
// int32 accumulation: exact and independent of order, given the model's bound on
// sum |a| + |b| (see the model's validate()).
void accumulate_stumps_ref(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                           std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                           std::span<std::int32_t> acc);

// The checks both CPU evaluations make: equal shapes, the row range, the accumulator
// size and every stump's channel; std::invalid_argument / std::out_of_range otherwise.
void check_stump_inputs(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                        std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                        std::span<const std::int32_t> acc);

// int32 addition that wraps like the shader's instead of being undefined on overflow
// (the model's bound keeps real sums from overflowing; this keeps a bad model defined).
inline std::int32_t wrapping_add(std::int32_t a, std::int32_t b) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(a) + static_cast<std::uint32_t>(b));
}

// Whether candidate `offset` of pixel (x, y) lands inside the width x height image.
inline bool candidate_inside(int x, int y, CandidateOffset offset, int width, int height) {
  const int x2 = x + offset.dx, y2 = y + offset.dy;
  return x2 >= 0 && y2 >= 0 && x2 < width && y2 < height;
}

}  // namespace matchboost
