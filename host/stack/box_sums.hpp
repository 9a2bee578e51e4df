#pragma once
// Box-sum queries on the Vulkan device (shaders/stack/box_sums.comp), identical to
// kernels_ref/box_sums.hpp. Integral planes are streamed in chunks of whole channels
// that fit one storage binding; each query is answered in the chunk holding its channel.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/box_sums.hpp"

#include <span>
#include <vector>

namespace matchboost {

class BoxSumKernel {
 public:
  // binding_limit: as for IntegralImageKernel.
  explicit BoxSumKernel(const vk::Context& context, std::uint64_t binding_limit = 0);

  std::vector<BoxSumResult> run(const IntegralPlanes& integral, std::span<const BoxQuery> queries);

  // Answers queries[i] for every i in `indices` into results[i], against integral planes
  // already on the device: `planes` holds the planes of channels first_channel, ...
  // (each query's channel must lie among them) of an integral image of `shape`.
  void run_resident(const vk::Buffer& planes, const IntegralShape& shape, std::uint32_t first_channel,
                    std::span<const BoxQuery> queries, std::span<const std::size_t> indices,
                    std::span<BoxSumResult> results);

 private:
  const vk::Context& context_;
  std::uint64_t binding_limit_;
  vk::ComputePipeline pipeline_;
  vk::CommandStream stream_;
};

}  // namespace matchboost
