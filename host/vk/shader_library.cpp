#include "host/vk/shader_library.hpp"

#include <stdexcept>
#include <string>

namespace matchboost {

std::span<const std::uint32_t> shader_spirv(std::string_view name) {
  const auto& blobs = shader_blobs();
  const auto it = blobs.find(name);
  if (it == blobs.end()) throw std::out_of_range("no embedded shader named '" + std::string(name) + "'");
  return it->second;
}

}  // namespace matchboost
