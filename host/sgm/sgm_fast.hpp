#pragma once
// The fast CPU path of SGM's aggregation: kernels_ref/sgm.hpp's recurrence, bit for bit,
// with each pixel's labels in 16-bit SIMD lanes (AVX2 where the CPU has it, else the
// baseline ISA) and the 8 paths as two sweeps of four, top-down and bottom-up, one per
// thread, each summing its paths into a volume of its own (the sums are exact integers,
// so their order does not matter).
#include "kernels_ref/sgm.hpp"
#include "util/cpu_dispatch.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// As sgm_aggregate (the same checks, the same result).
SgmSums sgm_aggregate_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                           int height, int disparities, const SgmParams& params,
                           FastCpuKernel kernel = FastCpuKernel::best);

// As sgm_aggregate_grid (the same checks, the same result).
SgmSums sgm_aggregate_grid_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                                int height, SgmLabelGrid grid, const SgmParams& params,
                                FastCpuKernel kernel = FastCpuKernel::best);

}  // namespace matchboost
