#include "host/vk/context.hpp"

#include "host/vk/check.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <iostream>
#include <sstream>

namespace matchboost::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

const char* type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  std::uint32_t count = 0;
  check(vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(count);
  check(vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
  devices.resize(count);
  return devices;
}

// The first queue family with compute support, preferring a compute-only one (on GPUs
// that is the asynchronous compute queue, free of graphics work).
std::uint32_t compute_queue_family(VkPhysicalDevice physical) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  std::uint32_t best = UINT32_MAX;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (best == UINT32_MAX) best = i;
    if (!(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) return i;
  }
  return best;
}

DeviceInfo read_info(VkPhysicalDevice physical) {
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  VkPhysicalDeviceMaintenance3Properties maintenance3{};
  maintenance3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
  maintenance3.pNext = &subgroup;
  VkPhysicalDeviceProperties2 props{};
  props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props.pNext = &maintenance3;
  vkGetPhysicalDeviceProperties2(physical, &props);
  const VkPhysicalDeviceLimits& limits = props.properties.limits;

  DeviceInfo info;
  info.name = props.properties.deviceName;
  info.type = type_name(props.properties.deviceType);
  info.api_version = props.properties.apiVersion;
  info.max_storage_buffer_range = limits.maxStorageBufferRange;
  info.max_memory_allocation_size = maintenance3.maxMemoryAllocationSize;
  info.min_storage_buffer_offset_alignment = limits.minStorageBufferOffsetAlignment;
  info.max_texel_buffer_elements = limits.maxTexelBufferElements;
  info.min_texel_buffer_offset_alignment = limits.minTexelBufferOffsetAlignment;
  info.max_uniform_buffer_range = limits.maxUniformBufferRange;
  info.min_uniform_buffer_offset_alignment = limits.minUniformBufferOffsetAlignment;
  std::copy_n(limits.maxComputeWorkGroupCount, 3, info.max_workgroup_count.begin());
  std::copy_n(limits.maxComputeWorkGroupSize, 3, info.max_workgroup_size.begin());
  info.max_workgroup_invocations = limits.maxComputeWorkGroupInvocations;
  info.max_shared_memory_bytes = limits.maxComputeSharedMemorySize;
  info.max_push_constant_bytes = limits.maxPushConstantsSize;
  info.subgroup_size = subgroup.subgroupSize;
  info.timestamp_period_ns = limits.timestampPeriod;

  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_heap_size = std::max(info.device_local_heap_size, memory.memoryHeaps[h].size);

  if (VK_API_VERSION_MINOR(info.api_version) >= 2 || VK_API_VERSION_MAJOR(info.api_version) > 1) {
    VkPhysicalDeviceDriverProperties driver{};
    driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
    VkPhysicalDeviceProperties2 with_driver{};
    with_driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    with_driver.pNext = &driver;
    vkGetPhysicalDeviceProperties2(physical, &with_driver);
    info.driver_id = driver.driverID;
    if (info.is_lavapipe()) info.max_shader_loop_iterations = 65535;
  }

  const std::uint32_t family = compute_queue_family(physical);
  if (family != UINT32_MAX) {
    std::uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
    info.timestamp_valid_bits = families[family].timestampValidBits;
  }
  return info;
}

VkInstance create_instance(bool validation) {
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    std::uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> available(count);
    vkEnumerateInstanceLayerProperties(&count, available.data());
    const bool found = std::any_of(available.begin(), available.end(), [](const VkLayerProperties& l) {
      return std::strcmp(l.layerName, kValidationLayer) == 0;
    });
    if (!found)
      throw std::runtime_error(std::string("Vulkan validation requested but ") + kValidationLayer +
                               " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "matchboost";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "matchboost";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult result = vkCreateInstance(&info, nullptr, &instance);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw VulkanError("vkCreateInstance: no Vulkan 1.1 driver found (install mesa-vulkan-drivers for lavapipe)", result);
  check(result, "vkCreateInstance");
  return instance;
}

}  // namespace

std::size_t choose_device(const std::vector<DeviceInfo>& infos, const std::string& selector) {
  if (infos.empty()) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  if (selector.empty()) {
    for (const char* preferred : {"discrete", "integrated"})
      for (std::size_t i = 0; i < infos.size(); ++i)
        if (infos[i].type == preferred) return i;
    return 0;
  }
  if (std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const std::size_t index = std::stoul(selector);
    if (index >= infos.size())
      throw std::runtime_error("--device " + selector + ": only " + std::to_string(infos.size()) +
                               " Vulkan device(s) found (see `matchboost devices`)");
    return index;
  }
  for (std::size_t i = 0; i < infos.size(); ++i)
    if ((lower(selector) == "lavapipe" && infos[i].is_lavapipe()) ||
        lower(infos[i].name).find(lower(selector)) != std::string::npos)
      return i;
  throw std::runtime_error("--device " + selector + ": no Vulkan device name contains it (see `matchboost devices`)");
}

std::string DeviceInfo::describe() const {
  std::ostringstream s;
  s << name << " [" << type << ", Vulkan " << VK_API_VERSION_MAJOR(api_version) << '.'
    << VK_API_VERSION_MINOR(api_version) << '.' << VK_API_VERSION_PATCH(api_version) << ']';
  return s.str();
}

VkDeviceSize DeviceInfo::largest_binding() const {
  VkDeviceSize limit = max_storage_buffer_range;
  if (max_memory_allocation_size != 0) limit = std::min(limit, max_memory_allocation_size);
  if (device_local_heap_size != 0) limit = std::min(limit, device_local_heap_size / 8);
  if (max_texel_buffer_elements != 0) limit = std::min<VkDeviceSize>(limit, VkDeviceSize{max_texel_buffer_elements} * 4);
  return limit;
}

VkDeviceSize DeviceInfo::binding_offset_alignment() const {
  // Each is a power of two, so the largest is a multiple of the others.
  return std::max({min_storage_buffer_offset_alignment, min_uniform_buffer_offset_alignment,
                   min_texel_buffer_offset_alignment, VkDeviceSize{1}});
}

std::vector<DeviceInfo> list_devices() {
  VkInstance instance = create_instance(false);
  std::vector<DeviceInfo> infos;
  try {
    for (VkPhysicalDevice p : physical_devices(instance)) infos.push_back(read_info(p));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return infos;
}

Context::Context(const ContextOptions& options) {
  instance_ = create_instance(options.validation);
  try {
    if (options.validation) {
      VkDebugUtilsMessengerCreateInfoEXT info{};
      info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
      info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      info.pfnUserCallback = &Context::on_debug_message;
      info.pUserData = this;
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      if (!create) throw std::runtime_error("VK_EXT_debug_utils is not available with the validation layer");
      check(create(instance_, &info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }

    const std::vector<VkPhysicalDevice> devices = physical_devices(instance_);
    std::vector<DeviceInfo> infos;
    for (VkPhysicalDevice p : devices) infos.push_back(read_info(p));
    const std::size_t chosen = choose_device(infos, options.device);
    physical_ = devices[chosen];
    info_ = infos[chosen];
    if (VK_API_VERSION_MINOR(info_.api_version) < 1 && VK_API_VERSION_MAJOR(info_.api_version) == 1)
      throw std::runtime_error(info_.name + ": Vulkan 1.1 is required");
    queue_family_ = compute_queue_family(physical_);
    if (queue_family_ == UINT32_MAX) throw std::runtime_error(info_.name + ": no queue family supports compute");
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{};
    queue_info.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info{};
    device_info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    check(vkCreateDevice(physical_, &device_info, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkPipelineCacheCreateInfo cache_info{};
    cache_info.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO;
    VkPipelineCache cache = VK_NULL_HANDLE;
    check(vkCreatePipelineCache(device_, &cache_info, nullptr, &cache), "vkCreatePipelineCache");
    pipeline_cache_ = UniquePipelineCache(device_, cache);
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  pipeline_cache_.reset();
  if (device_ != VK_NULL_HANDLE) vkDestroyDevice(device_, nullptr);
  device_ = VK_NULL_HANDLE;
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
}

std::uint32_t Context::memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required,
                                   VkMemoryPropertyFlags preferred) const {
  std::uint32_t fallback = UINT32_MAX;
  for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const VkMemoryPropertyFlags flags = memory_.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (fallback == UINT32_MAX) fallback = i;
  }
  if (fallback == UINT32_MAX)
    throw std::runtime_error(info_.name + ": no memory type with the required properties (flags 0x" +
                             [&] { std::ostringstream s; s << std::hex << required; return s.str(); }() + ")");
  return fallback;
}

VkDeviceSize Context::heap_size_of_type(std::uint32_t memory_type) const {
  return memory_.memoryHeaps[memory_.memoryTypes[memory_type].heapIndex].size;
}

std::vector<std::string> Context::take_validation_messages() {
  std::lock_guard lock(messages_mutex_);
  return std::exchange(messages_, {});
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                          VkDebugUtilsMessageTypeFlagsEXT,
                                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                          void* user) {
  auto* self = static_cast<Context*>(user);
  const std::string text = std::string(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error: " : "warning: ") +
                           (data && data->pMessage ? data->pMessage : "(no message)");
  std::cerr << "[vulkan validation] " << text << '\n';
  std::lock_guard lock(self->messages_mutex_);
  self->messages_.push_back(text);
  return VK_FALSE;
}

}  // namespace matchboost::vk
