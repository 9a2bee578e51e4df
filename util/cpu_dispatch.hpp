#pragma once
// The fast CPU kernels compile their hot loops twice, for AVX2 and for the baseline ISA,
// and choose at run time; tests run both on an AVX2 machine.

namespace matchboost {

enum class FastCpuKernel { best, baseline };

// Whether the AVX2 variant runs: requested (best) and supported by this CPU.
inline bool use_avx2(FastCpuKernel kernel) { return kernel == FastCpuKernel::best && __builtin_cpu_supports("avx2"); }

}  // namespace matchboost
