#include "host/vk/command_stream.hpp"

#include "host/vk/check.hpp"

#include <limits>
#include <mutex>

namespace matchboost::vk {

namespace {

// The device limits a binding of one descriptor type must respect, with their names.
struct BindingLimits {
  VkDeviceSize max_bytes, alignment;
  const char* range_name;
  const char* alignment_name;
};

BindingLimits limits_for(const DeviceInfo& info, VkDescriptorType type, VkDeviceSize texel) {
  switch (type) {
    case VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER:
      return {VkDeviceSize{info.max_texel_buffer_elements} * texel, info.min_texel_buffer_offset_alignment,
              "maxTexelBufferElements", "minTexelBufferOffsetAlignment"};
    case VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER:
      return {info.max_uniform_buffer_range, info.min_uniform_buffer_offset_alignment, "maxUniformBufferRange",
              "minUniformBufferOffsetAlignment"};
    default:
      return {info.max_storage_buffer_range, info.min_storage_buffer_offset_alignment, "maxStorageBufferRange",
              "minStorageBufferOffsetAlignment"};
  }
}

}  // namespace

CommandStream::CommandStream(const Context& context, std::uint32_t max_dispatches)
    : context_(context), max_dispatches_(max_dispatches), timestamps_(context, 2 * max_dispatches + 8) {
  const VkDevice device = context.device();
  VkCommandPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool_info.queueFamilyIndex = context.queue_family();
  VkCommandPool pool = VK_NULL_HANDLE;
  check(vkCreateCommandPool(device, &pool_info, nullptr, &pool), "vkCreateCommandPool");
  pool_ = UniqueCommandPool(device, pool);

  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(device, &alloc, &cmd_), "vkAllocateCommandBuffers");

  std::array<VkDescriptorPoolSize, 3> sizes{};
  sizes[0].type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  sizes[1].type = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  sizes[2].type = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  for (VkDescriptorPoolSize& size : sizes) size.descriptorCount = max_dispatches * kMaxBindingsPerDispatch;
  VkDescriptorPoolCreateInfo descriptor_info{};
  descriptor_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  descriptor_info.maxSets = max_dispatches;
  descriptor_info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  descriptor_info.pPoolSizes = sizes.data();
  VkDescriptorPool descriptors = VK_NULL_HANDLE;
  check(vkCreateDescriptorPool(device, &descriptor_info, nullptr, &descriptors), "vkCreateDescriptorPool");
  descriptors_ = UniqueDescriptorPool(device, descriptors);

  VkFenceCreateInfo fence_info{};
  fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  VkFence fence = VK_NULL_HANDLE;
  check(vkCreateFence(device, &fence_info, nullptr, &fence), "vkCreateFence");
  fence_ = UniqueFence(device, fence);
}

void CommandStream::begin() {
  if (recording_) throw std::logic_error("CommandStream::begin while already recording");
  check(vkResetDescriptorPool(context_.device(), descriptors_.get(), 0), "vkResetDescriptorPool");
  views_.clear();  // the last submission, which used them, has completed
  check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(cmd_, &info), "vkBeginCommandBuffer");
  timestamps_.reset(cmd_);
  dispatches_ = 0;
  recording_ = true;
}

void CommandStream::copy(const Buffer& src, VkDeviceSize src_offset, const Buffer& dst, VkDeviceSize dst_offset,
                         VkDeviceSize bytes, const std::string& label) {
  if (!recording_) throw std::logic_error("CommandStream::copy outside begin/submit");
  if (src_offset + bytes > src.size() || dst_offset + bytes > dst.size())
    throw std::out_of_range("CommandStream::copy (" + label + "): range outside a buffer");
  const bool timed = timestamps_.begin(cmd_, label);
  VkBufferCopy region{src_offset, dst_offset, bytes};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
  if (timed) timestamps_.end(cmd_);
}

void CommandStream::fill_zero(const Buffer& buffer, VkDeviceSize offset, VkDeviceSize bytes) {
  if (!recording_) throw std::logic_error("CommandStream::fill_zero outside begin/submit");
  if (offset % 4 != 0 || bytes % 4 != 0 || offset + bytes > buffer.size())
    throw std::out_of_range("CommandStream::fill_zero: range not 4-byte aligned or outside the buffer");
  vkCmdFillBuffer(cmd_, buffer.handle(), offset, bytes, 0u);
}

void CommandStream::dispatch(const ComputePipeline& pipeline, std::span<const BufferRange> bindings,
                             const void* push, std::uint32_t push_bytes, std::array<std::uint32_t, 3> groups,
                             const std::string& label) {
  if (!recording_) throw std::logic_error("CommandStream::dispatch outside begin/submit");
  const DeviceInfo& info = context_.info();
  if (dispatches_ >= max_dispatches_)
    throw std::logic_error("CommandStream: more than " + std::to_string(max_dispatches_) + " dispatches in one submission");
  if (bindings.size() != pipeline.desc().bindings || bindings.size() > kMaxBindingsPerDispatch)
    throw std::invalid_argument(label + ": " + std::to_string(bindings.size()) + " buffers bound, pipeline takes " +
                                std::to_string(pipeline.desc().bindings));
  if (push_bytes != pipeline.desc().push_constant_bytes)
    throw std::invalid_argument(label + ": push-constant size does not match the pipeline");
  for (int axis = 0; axis < 3; ++axis)
    if (groups[static_cast<std::size_t>(axis)] > info.max_workgroup_count[static_cast<std::size_t>(axis)])
      throw std::runtime_error(label + ": " + std::to_string(groups[static_cast<std::size_t>(axis)]) +
                               " workgroups on axis " + std::to_string(axis) + " exceed the device limit of " +
                               std::to_string(info.max_workgroup_count[static_cast<std::size_t>(axis)]));
  if (groups[0] == 0 || groups[1] == 0 || groups[2] == 0) return;

  VkDescriptorSetLayout set_layout = pipeline.set_layout();
  VkDescriptorSetAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  alloc.descriptorPool = descriptors_.get();
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &set_layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  check(vkAllocateDescriptorSets(context_.device(), &alloc, &set), "vkAllocateDescriptorSets");

  std::array<VkDescriptorBufferInfo, kMaxBindingsPerDispatch> buffer_infos{};
  std::array<VkBufferView, kMaxBindingsPerDispatch> view_handles{};
  std::array<VkWriteDescriptorSet, kMaxBindingsPerDispatch> writes{};
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    const BufferRange& b = bindings[i];
    const std::string name = label + ": binding " + std::to_string(i);
    const VkDeviceSize bytes = b.bytes == VK_WHOLE_SIZE ? b.buffer->size() - b.offset : b.bytes;
    if (b.offset + bytes > b.buffer->size()) throw std::out_of_range(name + " reaches past its buffer");
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = static_cast<std::uint32_t>(i);
    writes[i].descriptorCount = 1;
    const ReadOnlyBinding* read_only = pipeline.desc().read_only(static_cast<std::uint32_t>(i));
    writes[i].descriptorType = pipeline.desc().descriptor_type(static_cast<std::uint32_t>(i));
    const bool texels = writes[i].descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    const VkDeviceSize texel = texels ? texel_bytes(read_only->format) : 1;
    if (bytes % texel != 0) throw std::invalid_argument(name + " is not a whole number of texels");
    const BindingLimits limits = limits_for(info, writes[i].descriptorType, texel);
    if (bytes > limits.max_bytes)
      throw std::runtime_error(name + " of " + std::to_string(bytes) + " bytes exceeds " + limits.range_name + " (" +
                               std::to_string(limits.max_bytes) + " bytes); the caller must split the work");
    if (b.offset % limits.alignment != 0)
      throw std::invalid_argument(name + " offset is not aligned to " + limits.alignment_name);
    if (texels) {
      VkBufferViewCreateInfo view_info{};
      view_info.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO;
      view_info.buffer = b.buffer->handle();
      view_info.format = read_only->format;
      view_info.offset = b.offset;
      view_info.range = bytes;
      check(vkCreateBufferView(context_.device(), &view_info, nullptr, &view_handles[i]), "vkCreateBufferView");
      views_.emplace_back(context_.device(), view_handles[i]);
      writes[i].pTexelBufferView = &view_handles[i];
    } else {
      buffer_infos[i] = {b.buffer->handle(), b.offset, bytes};
      writes[i].pBufferInfo = &buffer_infos[i];
    }
  }
  vkUpdateDescriptorSets(context_.device(), static_cast<std::uint32_t>(bindings.size()), writes.data(), 0, nullptr);

  const bool timed = timestamps_.begin(cmd_, label);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0, 1, &set, 0, nullptr);
  if (push_bytes) vkCmdPushConstants(cmd_, pipeline.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  vkCmdDispatch(cmd_, groups[0], groups[1], groups[2]);
  if (timed) timestamps_.end(cmd_);
  ++dispatches_;
}

void CommandStream::barrier() {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                          VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_READ_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages | VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void CommandStream::submit_and_wait() {
  if (!recording_) throw std::logic_error("CommandStream::submit_and_wait without begin");
  recording_ = false;
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  const VkFence fence = fence_.get();
  check(vkResetFences(context_.device(), 1, &fence), "vkResetFences");
  {
    const std::lock_guard lock(context_.queue_mutex());
    check(vkQueueSubmit(context_.queue(), 1, &submit, fence), "vkQueueSubmit");
  }
  check(vkWaitForFences(context_.device(), 1, &fence, VK_TRUE, std::numeric_limits<std::uint64_t>::max()),
        "vkWaitForFences");
  times_ = timestamps_.read();
}

}  // namespace matchboost::vk
