#pragma once
// The fast CPU path of SGM's aggregation: kernels_ref/sgm.hpp's recurrence, bit for bit,
// with each pixel's disparities in 16-bit SIMD lanes (AVX2 where the CPU has it, else the
// baseline ISA) and the 8 paths split over threads, each thread summing its paths into a
// partial volume of its own (the sums are exact integers, so their order does not
// matter).
#include "kernels_ref/sgm.hpp"
#include "util/cpu_dispatch.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// As sgm_aggregate (the same checks, the same result).
SgmSums sgm_aggregate_fast(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey,
                                              int width, int height, int disparities, const SgmParams& params,
                                              FastCpuKernel kernel = FastCpuKernel::best);

}  // namespace matchboost
