#include "host/crf/device_transfer.hpp"

#include <algorithm>
#include <cstring>

namespace matchboost {

vk::Buffer upload_to_device(const vk::Context& context, vk::CommandStream& stream, std::span<const std::byte> bytes) {
  const std::size_t size = std::max<std::size_t>(bytes.size(), 4);
  vk::Buffer device(context, size, vk::MemoryUse::device);
  if (bytes.empty()) return device;
  vk::Buffer staging(context, bytes.size(), vk::MemoryUse::upload);
  std::memcpy(staging.mapped(), bytes.data(), bytes.size());
  staging.flush(0, bytes.size());
  stream.begin();
  stream.copy(staging, 0, device, 0, bytes.size(), "upload");
  stream.barrier();
  stream.submit_and_wait();
  return device;
}

void download_from_device(const vk::Context& context, vk::CommandStream& stream, const vk::Buffer& buffer,
                          std::span<std::byte> out) {
  if (out.empty()) return;
  vk::Buffer staging(context, out.size(), vk::MemoryUse::download);
  stream.begin();
  stream.copy(buffer, 0, staging, 0, out.size(), "download");
  stream.barrier();
  stream.submit_and_wait();
  staging.invalidate(0, out.size());
  std::memcpy(out.data(), staging.mapped(), out.size());
}

}  // namespace matchboost
