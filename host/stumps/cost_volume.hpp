#pragma once
// The classifier's response H(x, candidate) for every pixel and candidate of an image
// pair: stump evaluation over the two images' representation stacks, on the Vulkan
// device (shaders/stumps/stumps.comp) or the CPU reference (kernels_ref/stumps.hpp), bit for
// bit the same. Volumes are produced in bands of rows so any size fits the device.

#include "host/stack/representation_stack.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/stumps.hpp"

#include <array>
#include <functional>
#include <span>
#include <vector>

namespace matchboost {

// The stumps to evaluate, per representation, with thresholds already in integral
// units (see StumpSpec).
using StumpsByRepresentation = std::array<std::vector<StumpSpec>, kRepresentations>;

// Receives a band of rows [row_begin, row_end): int32 responses, fixed point with
// 1.0 = 65536, at acc[((y - row_begin) * width + x) * candidates + c]; candidates whose
// x2 lies outside image 2 hold 0 and are flagged by candidate_inside().
using BandConsumer = std::function<void(int row_begin, int row_end, std::span<const std::int32_t> acc)>;

struct CostVolumeStats {
  int bands = 0;
  int dispatches = 0;
  double kernel_ms = 0.0;  // GPU timestamps of the stump dispatches (device path)
};

// How CPU stacks are evaluated: the plain reference, or the fast CPU path
// (host/stumps/stumps_fast.hpp), bit-identical to it.
enum class CpuEvaluation { reference, fast };

// Both stacks must be on the same path and of the same size. `rows_per_band` 0 picks
// the largest band that fits (device: the binding limit; CPU: 16 rows).
void compute_cost_volume(const RepresentationStack& image1, const RepresentationStack& image2,
                         const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                         const BandConsumer& consume, const vk::Context* context = nullptr, int rows_per_band = 0,
                         std::uint64_t binding_limit = 0, CostVolumeStats* stats = nullptr,
                         CpuEvaluation cpu_evaluation = CpuEvaluation::reference);

// Throws std::out_of_range for the first stump on a channel the stack does not hold
// (e.g. on a bag of words it was configured not to compute: StackConfig::computed_bags).
void check_stump_channels(const RepresentationStack& image, const StumpsByRepresentation& stumps);

// The CPU paths' work for rows [row_begin, row_end) of host stacks: adds the volume of
// those rows to acc (laid out as a band above; int32, wrapping).
void accumulate_cost_rows(const RepresentationStack& image1, const RepresentationStack& image2,
                          const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates, int row_begin,
                          int row_end, std::span<std::int32_t> acc, CpuEvaluation evaluation = CpuEvaluation::reference);

}  // namespace matchboost
