#pragma once
// Move-only RAII owner of one Vulkan handle created from a VkDevice (or VkInstance).

#include <vulkan/vulkan.h>

#include <utility>

namespace matchboost::vk {

// Parent: VkDevice or VkInstance. Destroy: vkDestroyX / vkFreeMemory with the
// (parent, handle, allocator) signature every such Vulkan call shares.
template <typename Parent, typename Handle, auto Destroy>
class Owned {
 public:
  Owned() = default;
  Owned(Parent parent, Handle handle) : parent_(parent), handle_(handle) {}
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Owned(Owned&& other) noexcept
      : parent_(other.parent_), handle_(std::exchange(other.handle_, Handle(VK_NULL_HANDLE))) {}
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      reset();
      parent_ = other.parent_;
      handle_ = std::exchange(other.handle_, Handle(VK_NULL_HANDLE));
    }
    return *this;
  }
  ~Owned() { reset(); }

  Handle get() const { return handle_; }
  explicit operator bool() const { return handle_ != Handle(VK_NULL_HANDLE); }

  void reset() {
    if (handle_ != Handle(VK_NULL_HANDLE)) Destroy(parent_, handle_, nullptr);
    handle_ = Handle(VK_NULL_HANDLE);
  }

 private:
  Parent parent_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

template <typename Handle, auto Destroy>
using DeviceOwned = Owned<VkDevice, Handle, Destroy>;

using UniqueBuffer = DeviceOwned<VkBuffer, vkDestroyBuffer>;
using UniqueBufferView = DeviceOwned<VkBufferView, vkDestroyBufferView>;
using UniqueMemory = DeviceOwned<VkDeviceMemory, vkFreeMemory>;
using UniqueShaderModule = DeviceOwned<VkShaderModule, vkDestroyShaderModule>;
using UniqueDescriptorSetLayout = DeviceOwned<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using UniquePipelineLayout = DeviceOwned<VkPipelineLayout, vkDestroyPipelineLayout>;
using UniquePipeline = DeviceOwned<VkPipeline, vkDestroyPipeline>;
using UniquePipelineCache = DeviceOwned<VkPipelineCache, vkDestroyPipelineCache>;
using UniqueCommandPool = DeviceOwned<VkCommandPool, vkDestroyCommandPool>;
using UniqueDescriptorPool = DeviceOwned<VkDescriptorPool, vkDestroyDescriptorPool>;
using UniqueFence = DeviceOwned<VkFence, vkDestroyFence>;
using UniqueQueryPool = DeviceOwned<VkQueryPool, vkDestroyQueryPool>;

}  // namespace matchboost::vk
