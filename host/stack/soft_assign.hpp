#pragma once
// Soft assignment on the Vulkan device (shaders/stack/soft_assign.comp); the reference and
// the definition are in kernels_ref/soft_assign.hpp. Descriptors are streamed through
// the device in chunks of pixels sized to the storage-binding limit.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/soft_assign.hpp"

#include <map>

namespace matchboost {

class SoftAssignKernel {
 public:
  // binding_limit: as for IntegralImageKernel.
  explicit SoftAssignKernel(const vk::Context& context, std::uint64_t binding_limit = 0);

  SoftAssignment run(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                     const SoftAssignParams& params, double* kernel_ms = nullptr);

 private:
  const vk::ComputePipeline& pipeline(int vec4s);

  const vk::Context& context_;
  std::uint64_t binding_limit_;
  std::map<int, vk::ComputePipeline> pipelines_;  // one specialization per descriptor size in vec4s
  vk::CommandStream stream_;
};

}  // namespace matchboost
