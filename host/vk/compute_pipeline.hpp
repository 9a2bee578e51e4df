#pragma once
// A compute pipeline built from an embedded shader: its descriptor-set layout (buffers
// at bindings 0..n-1: storage buffers unless listed as read-only bindings of another
// type), push-constant range and specialization constants.

#include "host/vk/context.hpp"
#include "host/vk/handle.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace matchboost::vk {

// A binding a shader reads as a uniform buffer or a uniform texel buffer instead of a
// storage buffer. CPU drivers may load from those far faster: lavapipe turns a storage-
// buffer load at a per-invocation address into a branchy loop over the invocations,
// but gathers texel fetches and uniform-buffer loads, and loads a uniform buffer at a
// uniform address once.
struct ReadOnlyBinding {
  std::uint32_t binding = 0;
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;  // or VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
  VkFormat format = VK_FORMAT_UNDEFINED;                      // a texel buffer's format (texel_bytes)

  static ReadOnlyBinding uniform(std::uint32_t binding) { return {binding, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_FORMAT_UNDEFINED}; }
  static ReadOnlyBinding texels(std::uint32_t binding, VkFormat format) {
    return {binding, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, format};
  }
};

// Bytes per texel of the texel-buffer formats the kernels use (one, two or four 32-bit
// components); 0 for any other format.
std::uint32_t texel_bytes(VkFormat format);

struct PipelineDesc {
  PipelineDesc(std::string shader_stem, std::uint32_t buffers, std::uint32_t push_bytes,
               std::vector<std::uint32_t> constants = {}, std::vector<ReadOnlyBinding> read_only = {})
      : shader(std::move(shader_stem)),
        bindings(buffers),
        push_constant_bytes(push_bytes),
        specialization(std::move(constants)),
        read_only_bindings(std::move(read_only)) {}

  std::string shader;               // file stem in shaders/
  std::uint32_t bindings = 0;       // bindings 0 .. bindings-1 of set 0
  std::uint32_t push_constant_bytes = 0;
  std::vector<std::uint32_t> specialization;         // constant_id i = specialization[i]
  std::vector<ReadOnlyBinding> read_only_bindings;   // the bindings that are not storage buffers

  // How `binding` is read, or nullptr for a storage buffer.
  const ReadOnlyBinding* read_only(std::uint32_t binding) const;
  VkDescriptorType descriptor_type(std::uint32_t binding) const;
};

class ComputePipeline {
 public:
  ComputePipeline(const Context& context, PipelineDesc desc);

  const PipelineDesc& desc() const { return desc_; }
  VkPipeline pipeline() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkDescriptorSetLayout set_layout() const { return set_layout_.get(); }

 private:
  PipelineDesc desc_;
  UniqueDescriptorSetLayout set_layout_;
  UniquePipelineLayout layout_;
  UniquePipeline pipeline_;
};

}  // namespace matchboost::vk
