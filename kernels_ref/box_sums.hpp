#pragma once
// Box-sum queries: the reference of shaders/stack/box_sums.comp.

#include "kernels_ref/box_sum.hpp"
#include "kernels_ref/integral.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// A rectangle relative to a grid position (pixel or cell) on one channel.
struct BoxQuery {
  int px = 0;
  int py = 0;
  box::BoxRect rect{};
  std::uint32_t channel = 0;
};

struct BoxSumResult {
  std::int32_t sum = 0;
  std::int32_t area = 0;
  bool operator==(const BoxSumResult&) const = default;
};

// Throws std::out_of_range if a query names a channel the integral image lacks.
std::vector<BoxSumResult> box_sums_ref(const IntegralPlanes& integral, std::span<const BoxQuery> queries);

}  // namespace matchboost
