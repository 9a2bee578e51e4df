#include "host/vk/buffer.hpp"

#include "host/vk/check.hpp"

#include <sstream>

namespace matchboost::vk {

namespace {

std::string mib(VkDeviceSize bytes) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << static_cast<double>(bytes) / (1024.0 * 1024.0) << " MiB";
  return s.str();
}

}  // namespace

Buffer::Buffer(const Context& context, VkDeviceSize bytes, MemoryUse use)
    : device_(context.device()), size_(bytes) {
  const DeviceInfo& info = context.info();
  if (bytes == 0) throw std::invalid_argument("Buffer: zero-sized buffer");
  if (info.max_memory_allocation_size != 0 && bytes > info.max_memory_allocation_size)
    throw std::runtime_error("cannot allocate " + mib(bytes) + " on " + info.name + ": above the device's " +
                             mib(info.max_memory_allocation_size) + " allocation limit");

  VkBufferCreateInfo buffer_info{};
  buffer_info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  buffer_info.size = bytes;
  buffer_info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  switch (use) {
    case MemoryUse::device:
      buffer_info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT |
                          VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                          VK_BUFFER_USAGE_TRANSFER_DST_BIT;
      break;
    case MemoryUse::upload: buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT; break;
    case MemoryUse::download: buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT; break;
  }
  VkBuffer buffer = VK_NULL_HANDLE;
  check(vkCreateBuffer(device_, &buffer_info, nullptr, &buffer), "vkCreateBuffer");
  buffer_ = UniqueBuffer(device_, buffer);

  VkMemoryRequirements requirements{};
  vkGetBufferMemoryRequirements(device_, buffer, &requirements);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (use) {
    case MemoryUse::device: required = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryUse::upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryUse::download:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  const std::uint32_t type = context.memory_type(requirements.memoryTypeBits, required, preferred);
  if (requirements.size > context.heap_size_of_type(type))
    throw std::runtime_error("cannot allocate " + mib(requirements.size) + " on " + info.name +
                             ": larger than its whole memory heap (" + mib(context.heap_size_of_type(type)) + ")");

  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = requirements.size;
  alloc.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const VkResult result = vkAllocateMemory(device_, &alloc, nullptr, &memory);
  if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw VulkanError("allocating " + mib(requirements.size) + " on " + info.name +
                          " (the heap is full: reduce the work per pass)", result);
  check(result, "vkAllocateMemory");
  memory_ = UniqueMemory(device_, memory);
  check(vkBindBufferMemory(device_, buffer, memory, 0), "vkBindBufferMemory");

  if (use != MemoryUse::device) {
    check(vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
    VkPhysicalDeviceMemoryProperties props{};
    vkGetPhysicalDeviceMemoryProperties(context.physical_device(), &props);
    coherent_ = (props.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    VkPhysicalDeviceProperties device_props{};
    vkGetPhysicalDeviceProperties(context.physical_device(), &device_props);
    atom_ = device_props.limits.nonCoherentAtomSize;
  }
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    if (mapped_) vkUnmapMemory(device_, memory_.get());
    device_ = other.device_;
    size_ = other.size_;
    atom_ = other.atom_;
    coherent_ = other.coherent_;
    buffer_ = std::move(other.buffer_);
    memory_ = std::move(other.memory_);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

Buffer::~Buffer() {
  if (mapped_) vkUnmapMemory(device_, memory_.get());
}

namespace {

VkMappedMemoryRange atom_aligned_range(VkDeviceMemory memory, VkDeviceSize offset, VkDeviceSize bytes,
                                       VkDeviceSize atom, VkDeviceSize size) {
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory;
  range.offset = offset / atom * atom;
  const VkDeviceSize end = offset + bytes;
  range.size = end >= size ? VK_WHOLE_SIZE : ((end + atom - 1) / atom * atom - range.offset);
  return range;
}

}  // namespace

void Buffer::flush(VkDeviceSize offset, VkDeviceSize bytes) const {
  if (coherent_ || !mapped_) return;
  const VkMappedMemoryRange range = atom_aligned_range(memory_.get(), offset, bytes, atom_, size_);
  check(vkFlushMappedMemoryRanges(device_, 1, &range), "vkFlushMappedMemoryRanges");
}

void Buffer::invalidate(VkDeviceSize offset, VkDeviceSize bytes) const {
  if (coherent_ || !mapped_) return;
  const VkMappedMemoryRange range = atom_aligned_range(memory_.get(), offset, bytes, atom_, size_);
  check(vkInvalidateMappedMemoryRanges(device_, 1, &range), "vkInvalidateMappedMemoryRanges");
}

}  // namespace matchboost::vk
