#pragma once
// A VkBuffer with its own memory: device-local for kernels, or host-visible staging
// for uploads and downloads.

#include "host/vk/context.hpp"
#include "host/vk/handle.hpp"

#include <cstddef>
#include <cstdint>
#include <utility>

namespace matchboost::vk {

enum class MemoryUse {
  device,    // device-local; reached by kernels and transfer copies only
  upload,    // host-visible, written by the host, read by transfer
  download,  // host-visible (cached where possible), written by transfer, read by the host
};

class Buffer {
 public:
  Buffer() = default;
  // Throws a clear error if `bytes` exceeds the device's allocation limit or heap, or
  // if the allocation fails.
  Buffer(const Context& context, VkDeviceSize bytes, MemoryUse use);
  Buffer(Buffer&& other) noexcept { *this = std::move(other); }
  Buffer& operator=(Buffer&&) noexcept;
  ~Buffer();

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  // Host pointer of a staging buffer (persistently mapped); null for device buffers.
  void* mapped() const { return mapped_; }
  // Makes host writes visible to the device / device writes visible to the host on
  // memory that is not host-coherent; no-ops on coherent memory.
  void flush(VkDeviceSize offset, VkDeviceSize bytes) const;
  void invalidate(VkDeviceSize offset, VkDeviceSize bytes) const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  VkDeviceSize atom_ = 1;
  bool coherent_ = true;
  UniqueBuffer buffer_;
  UniqueMemory memory_;
  void* mapped_ = nullptr;
};

// `value` rounded up to a multiple of `multiple` (binding sizes and offsets).
constexpr std::uint64_t round_up(std::uint64_t value, std::uint64_t multiple) {
  return (value + multiple - 1) / multiple * multiple;
}

// A byte range of a buffer, as bound to one storage-buffer binding.
struct BufferRange {
  const Buffer* buffer = nullptr;
  VkDeviceSize offset = 0;
  VkDeviceSize bytes = VK_WHOLE_SIZE;
};

}  // namespace matchboost::vk
