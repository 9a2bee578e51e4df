#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <stdexcept>

namespace matchboost {

std::uint64_t effective_binding_limit(std::uint64_t device_limit, std::uint64_t requested) {
  return requested == 0 ? device_limit : std::min(requested, device_limit);
}

ChannelChunks plan_channel_chunks(int channels, std::size_t bytes_per_channel_a, std::size_t bytes_per_channel_b,
                                  std::uint64_t binding_limit, std::uint32_t max_groups, const std::string& what) {
  const std::size_t widest = std::max(bytes_per_channel_a, bytes_per_channel_b);
  if (widest == 0 || channels < 1) throw std::invalid_argument(what + ": nothing to split");
  if (widest > binding_limit)
    throw std::runtime_error(what + ": one channel needs " + std::to_string(widest) +
                             " bytes, more than the device's largest storage binding (" +
                             std::to_string(binding_limit) + " bytes); use a smaller image");
  const std::uint64_t by_bytes = binding_limit / widest;
  const std::uint64_t per_chunk = std::min<std::uint64_t>({by_bytes, max_groups, static_cast<std::uint64_t>(channels)});
  return ChannelChunks{channels, static_cast<int>(per_chunk)};
}

}  // namespace matchboost
