#pragma once
// The Vulkan instance, the chosen physical device, a logical device with one compute
// queue, and the device limits that the rest of matchboost must respect.

#include "host/vk/handle.hpp"

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace matchboost::vk {

// What matchboost reads off a device at run time; no limit is assumed.
struct DeviceInfo {
  std::string name;
  std::string type;  // "discrete", "integrated", "virtual", "cpu", "other"
  VkDriverId driver_id{};  // 0 where the device is older than Vulkan 1.2 and does not say
  std::uint32_t api_version = 0;
  VkDeviceSize max_storage_buffer_range = 0;
  VkDeviceSize max_memory_allocation_size = 0;
  VkDeviceSize device_local_heap_size = 0;
  VkDeviceSize min_storage_buffer_offset_alignment = 0;
  std::uint32_t max_texel_buffer_elements = 0;
  VkDeviceSize min_texel_buffer_offset_alignment = 0;
  std::uint32_t max_uniform_buffer_range = 0;
  VkDeviceSize min_uniform_buffer_offset_alignment = 0;
  std::array<std::uint32_t, 3> max_workgroup_count{};
  std::array<std::uint32_t, 3> max_workgroup_size{};
  std::uint32_t max_workgroup_invocations = 0;
  std::uint32_t max_shared_memory_bytes = 0;
  std::uint32_t max_push_constant_bytes = 0;
  std::uint32_t subgroup_size = 0;
  float timestamp_period_ns = 0.0f;
  std::uint32_t timestamp_valid_bits = 0;

  // Loop iterations one shader invocation may run in total, all loops together, before
  // the driver silently ends the loops; 0 = no such limit known. llvmpipe (lavapipe)
  // has 65535 (LP_MAX_TGSI_LOOP_ITERATIONS) and reports it nowhere, so it is set from
  // the driver ID. Kernels with long loops check their iteration count against it.
  std::uint32_t max_shader_loop_iterations = 0;

  std::string describe() const;  // one line: name, type, API version
  // A discrete or integrated GPU: what matchboost runs on by default (host/pipeline/compute_path.hpp).
  bool is_gpu() const { return type == "discrete" || type == "integrated"; }
  // Mesa's software device, which `--device lavapipe` names (its device name says "llvmpipe").
  bool is_lavapipe() const { return driver_id == VK_DRIVER_ID_MESA_LLVMPIPE; }
  // The largest single buffer a kernel should bind: maxStorageBufferRange, but also no
  // more than the allocation limit and an eighth of device-local memory, so that a
  // kernel's few chunk buffers (inputs, outputs, staging) always fit together, and no
  // more than maxTexelBufferElements 32-bit texels, so that any of them can be read
  // as a texel buffer.
  VkDeviceSize largest_binding() const;
  // An offset alignment that suits every kind of binding (storage, uniform, texel).
  VkDeviceSize binding_offset_alignment() const;
};

struct ContextOptions {
  // "" picks the default (first discrete, then integrated GPU, else any other device,
  // lavapipe included); a number is an index into the enumeration order; "lavapipe" is
  // Mesa's software device; anything else is matched case-insensitively against device
  // names.
  std::string device;
  // Enables VK_LAYER_KHRONOS_validation; it is an error if the layer is missing.
  bool validation = false;
};

// Devices in enumeration order, as `--device N` numbers them.
std::vector<DeviceInfo> list_devices();
// The index in `infos` that ContextOptions::device `selector` names; throws
// std::runtime_error naming the selector when none does (or there is no device at all).
std::size_t choose_device(const std::vector<DeviceInfo>& infos, const std::string& selector);

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  // Held around every vkQueueSubmit: Vulkan requires queue access to be externally
  // synchronised, and a batch prepares the next pair on one thread while another
  // evaluates the current one on the same queue.
  std::mutex& queue_mutex() const { return queue_mutex_; }
  std::uint32_t queue_family() const { return queue_family_; }
  VkPipelineCache pipeline_cache() const { return pipeline_cache_.get(); }
  const DeviceInfo& info() const { return info_; }

  // Index of a memory type allowed by `type_bits` with all `required` flags, preferring
  // one that also has `preferred`; throws if none exists.
  std::uint32_t memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;
  VkDeviceSize heap_size_of_type(std::uint32_t memory_type) const;

  // Validation-layer messages (warnings and errors) since the last call; always empty
  // when validation is off.
  std::vector<std::string> take_validation_messages();

 private:
  void release();
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                         VkDebugUtilsMessageTypeFlagsEXT types,
                                                         const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                         void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  UniquePipelineCache pipeline_cache_;

  mutable std::mutex queue_mutex_;
  std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

}  // namespace matchboost::vk
