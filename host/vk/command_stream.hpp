#pragma once
// Records transfers and compute dispatches into one command buffer, submits it with a
// fence and waits; descriptor sets are allocated per dispatch from a pool that is reset
// with every recording, and each command can be timed with GPU timestamps.

#include "host/vk/buffer.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "host/vk/handle.hpp"
#include "host/vk/timestamps.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace matchboost::vk {

class CommandStream {
 public:
  // `max_dispatches`: dispatches recorded between begin() and submit_and_wait().
  explicit CommandStream(const Context& context, std::uint32_t max_dispatches = 64);

  void begin();
  void copy(const Buffer& src, VkDeviceSize src_offset, const Buffer& dst, VkDeviceSize dst_offset,
            VkDeviceSize bytes, const std::string& label);
  void fill_zero(const Buffer& buffer, VkDeviceSize offset, VkDeviceSize bytes);
  // Throws if `groups` exceeds the device's maxComputeWorkGroupCount or a binding
  // exceeds maxStorageBufferRange (a texel buffer: maxTexelBufferElements; a uniform
  // buffer: maxUniformBufferRange).
  void dispatch(const ComputePipeline& pipeline, std::span<const BufferRange> bindings, const void* push,
                std::uint32_t push_bytes, std::array<std::uint32_t, 3> groups, const std::string& label);
  // Orders everything recorded so far (transfers and shader writes) before what follows.
  void barrier();
  void submit_and_wait();
  // Per-command GPU times of the last submission (empty without timestamp support).
  const std::vector<KernelTime>& times() const { return times_; }

 private:
  static constexpr std::uint32_t kMaxBindingsPerDispatch = 8;

  const Context& context_;
  std::uint32_t max_dispatches_;
  std::uint32_t dispatches_ = 0;
  bool recording_ = false;
  UniqueCommandPool pool_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  UniqueDescriptorPool descriptors_;
  std::vector<UniqueBufferView> views_;  // texel-buffer views of the recording's dispatches
  UniqueFence fence_;
  TimestampQueries timestamps_;
  std::vector<KernelTime> times_;
};

}  // namespace matchboost::vk
