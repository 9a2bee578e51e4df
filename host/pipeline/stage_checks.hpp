#pragma once
// How a device result is judged against the CPU reference, shared by `matchboost bench`
// (which refuses to report a speed for a wrong result) and verify (host/pipeline/verify.hpp,
// which judges every stage).

#include "host/stack/representation_stack.hpp"
#include "host/stumps/cost_volume.hpp"

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// Soft assignment is the one stage that is not exact across devices: a pixel nearly
// equidistant from two words may rank them either way (float distances summed in a
// different order). At least this share of (pixel, rank) words must agree.
inline constexpr double kMinAssignmentAgreement = 0.99;

// Share of (pixel, rank) entries, over all four bags of words, whose word agrees.
double assignment_agreement(const StackIntermediates& a, const StackIntermediates& b);

// Number of positions where two equally long sequences differ (their sizes' difference
// counts as that many more).
template <typename T>
long long count_differences(std::span<const T> a, std::span<const T> b) {
  long long n = a.size() > b.size() ? static_cast<long long>(a.size() - b.size()) : static_cast<long long>(b.size() - a.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) n += a[i] != b[i];
  return n;
}

// The whole int32 response volume of a pair (compute_cost_volume's bands, in row order).
std::vector<std::int32_t> response_volume(const RepresentationStack& first, const RepresentationStack& second,
                                          const StumpsByRepresentation& stumps,
                                          std::span<const CandidateOffset> candidates, const vk::Context* context,
                                          CpuEvaluation evaluation);

}  // namespace matchboost
