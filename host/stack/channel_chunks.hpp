#pragma once
// Splitting channel-planar work so that every binding stays within the device's
// maxStorageBufferRange (and workgroup-count limit): work is done in chunks of whole
// channels, each chunk one dispatch per binding.

#include <cstddef>
#include <cstdint>
#include <string>

namespace matchboost {

struct ChannelChunks {
  int channels = 0;            // total
  int channels_per_chunk = 0;  // all chunks but possibly the last are this size
  int count() const { return channels_per_chunk == 0 ? 0 : (channels + channels_per_chunk - 1) / channels_per_chunk; }
  int first(int chunk) const { return chunk * channels_per_chunk; }
  int size(int chunk) const {
    const int rest = channels - first(chunk);
    return rest < channels_per_chunk ? rest : channels_per_chunk;
  }
};

// The binding size a kernel splits its work by: the device's maxStorageBufferRange, or
// a smaller `requested` one (0 = no request). A request can never raise the device limit.
std::uint64_t effective_binding_limit(std::uint64_t device_limit, std::uint64_t requested);

// The largest chunk whose every binding (bytes_per_channel_a / _b per channel) fits
// `binding_limit` and whose channel count fits `max_groups`. Throws std::runtime_error
// naming `what` when even one channel does not fit a binding.
ChannelChunks plan_channel_chunks(int channels, std::size_t bytes_per_channel_a, std::size_t bytes_per_channel_b,
                                  std::uint64_t binding_limit, std::uint32_t max_groups, const std::string& what);

}  // namespace matchboost
