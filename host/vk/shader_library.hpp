#pragma once
// The SPIR-V of every shaders/*.comp, compiled at build time and linked into the
// binary (cmake/EmbedShaders.cmake), looked up by the shader's file stem.

#include <cstdint>
#include <map>
#include <span>
#include <string_view>

namespace matchboost {

const std::map<std::string_view, std::span<const std::uint32_t>>& shader_blobs();

// Throws std::out_of_range naming the shader if it was not built in.
std::span<const std::uint32_t> shader_spirv(std::string_view name);

}  // namespace matchboost
