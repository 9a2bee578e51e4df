#include "host/pipeline/stage_checks.hpp"

#include <algorithm>

namespace matchboost {

double assignment_agreement(const StackIntermediates& a, const StackIntermediates& b) {
  std::size_t entries = 0, agreeing = 0;
  for (std::size_t bag = 0; bag < kBagsOfWords; ++bag) {
    const std::vector<std::uint32_t>& x = a.assignments[bag].words;
    const std::vector<std::uint32_t>& y = b.assignments[bag].words;
    const std::size_t n = std::min(x.size(), y.size());
    for (std::size_t i = 0; i < n; ++i) agreeing += x[i] == y[i];
    entries += std::max(x.size(), y.size());
  }
  return entries == 0 ? 1.0 : static_cast<double>(agreeing) / static_cast<double>(entries);
}

std::vector<std::int32_t> response_volume(const RepresentationStack& first, const RepresentationStack& second,
                                          const StumpsByRepresentation& stumps,
                                          std::span<const CandidateOffset> candidates, const vk::Context* context,
                                          CpuEvaluation evaluation) {
  const std::size_t per_row = static_cast<std::size_t>(first.width()) * candidates.size();
  std::vector<std::int32_t> volume(per_row * static_cast<std::size_t>(first.height()));
  compute_cost_volume(
      first, second, stumps, candidates,
      [&](int row_begin, int, std::span<const std::int32_t> acc) {
        std::copy(acc.begin(), acc.end(), volume.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(row_begin) * per_row));
      },
      context, 0, 0, nullptr, evaluation);
  return volume;
}

}  // namespace matchboost
