#pragma once
// Whole-buffer transfers the CRF's device path does once per run or per iteration:
// host data into a new device-local buffer, and a device buffer's bytes back to the host,
// each through a staging buffer and one submission on the given stream.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/context.hpp"

#include <cstddef>
#include <span>

namespace matchboost {

// A device buffer holding a copy of `bytes` (at least 4 bytes are allocated, so empty
// data still gives a bindable buffer).
vk::Buffer upload_to_device(const vk::Context& context, vk::CommandStream& stream, std::span<const std::byte> bytes);

template <typename T>
vk::Buffer upload_to_device(const vk::Context& context, vk::CommandStream& stream, std::span<const T> values) {
  return upload_to_device(context, stream, std::as_bytes(values));
}

// The first out.size() bytes of `buffer`.
void download_from_device(const vk::Context& context, vk::CommandStream& stream, const vk::Buffer& buffer,
                          std::span<std::byte> out);

}  // namespace matchboost
