#pragma once
// The fast CPU soft assignment, bit-identical to kernels_ref/soft_assign.hpp: the
// reference sums each word's squared distance sequentially over dimensions, a chain
// the compiler cannot vectorise without reordering it. Here the centres are stored in
// blocks of kWordLanes words, dimension-major, so one vector lane per word runs exactly
// the reference's sequence of float operations (subtract, multiply, add; no fused
// multiply-add: the core library builds with -ffp-contract=off), and several blocks
// are in flight at once to hide the addition's latency. Ranking, kernel weights and
// quantization then run the reference's own code on the same distances, in the same
// word order, so the result is the same bits.
// The distance loop is compiled for AVX2 and for the baseline ISA, chosen at run time.

#include "kernels_ref/soft_assign.hpp"
#include "util/cpu_dispatch.hpp"

#include <vector>

namespace matchboost {

// A codebook's centres in the blocked layout the fast path reads: block b, dimension i,
// lane l holds centre b * kWordLanes + l (+inf past the last word, so padding never
// ranks).
struct BlockedCentres {
  static constexpr int kWordLanes = 8;
  int words = 0, dims = 0, blocks = 0;
  std::vector<float> values;  // blocks x dims x kWordLanes

  explicit BlockedCentres(const WordCentres& codebook);
};

// The same contract and result as soft_assign_ref (including its input checks).
SoftAssignment soft_assign_fast(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                                const SoftAssignParams& params, FastCpuKernel kernel = FastCpuKernel::best);

}  // namespace matchboost
