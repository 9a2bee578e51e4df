#include "host/vk/compute_pipeline.hpp"

#include "host/vk/check.hpp"
#include "host/vk/shader_library.hpp"

#include <stdexcept>
#include <string>

namespace matchboost::vk {

std::uint32_t texel_bytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R32_UINT:
    case VK_FORMAT_R32_SINT:
    case VK_FORMAT_R32_SFLOAT: return 4;
    case VK_FORMAT_R32G32_SINT:
    case VK_FORMAT_R32G32_SFLOAT: return 8;
    case VK_FORMAT_R32G32B32A32_UINT:
    case VK_FORMAT_R32G32B32A32_SINT:
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: return 0;
  }
}

const ReadOnlyBinding* PipelineDesc::read_only(std::uint32_t binding) const {
  for (const ReadOnlyBinding& r : read_only_bindings)
    if (r.binding == binding) return &r;
  return nullptr;
}

VkDescriptorType PipelineDesc::descriptor_type(std::uint32_t binding) const {
  const ReadOnlyBinding* r = read_only(binding);
  return r ? r->type : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

ComputePipeline::ComputePipeline(const Context& context, PipelineDesc desc) : desc_(std::move(desc)) {
  const VkDevice device = context.device();
  if (desc_.push_constant_bytes > context.info().max_push_constant_bytes)
    throw std::runtime_error(desc_.shader + ": " + std::to_string(desc_.push_constant_bytes) +
                             " bytes of push constants exceed the device's " +
                             std::to_string(context.info().max_push_constant_bytes));

  for (const ReadOnlyBinding& r : desc_.read_only_bindings) {
    if (r.binding >= desc_.bindings)
      throw std::invalid_argument(desc_.shader + ": read-only binding " + std::to_string(r.binding) + " outside its " +
                                  std::to_string(desc_.bindings) + " bindings");
    if ((r.type == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER) != (texel_bytes(r.format) != 0))
      throw std::invalid_argument(desc_.shader + ": binding " + std::to_string(r.binding) +
                                  ": a texel buffer needs one of the 32-bit formats, a uniform buffer none");
  }
  std::vector<VkDescriptorSetLayoutBinding> bindings(desc_.bindings);
  for (std::uint32_t i = 0; i < desc_.bindings; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = desc_.descriptor_type(i);
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo set_info{};
  set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  set_info.bindingCount = desc_.bindings;
  set_info.pBindings = bindings.data();
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  check(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout), "vkCreateDescriptorSetLayout");
  set_layout_ = UniqueDescriptorSetLayout(device, set_layout);

  VkPushConstantRange push{};
  push.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  push.size = desc_.push_constant_bytes;
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout;
  layout_info.pushConstantRangeCount = desc_.push_constant_bytes ? 1u : 0u;
  layout_info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  check(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout), "vkCreatePipelineLayout");
  layout_ = UniquePipelineLayout(device, layout);

  const std::span<const std::uint32_t> spirv = shader_spirv(desc_.shader);
  VkShaderModuleCreateInfo module_info{};
  module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  module_info.codeSize = spirv.size_bytes();
  module_info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  check(vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule");
  const UniqueShaderModule shader_module(device, module);

  std::vector<VkSpecializationMapEntry> entries(desc_.specialization.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    entries[i].constantID = static_cast<std::uint32_t>(i);
    entries[i].offset = static_cast<std::uint32_t>(i * sizeof(std::uint32_t));
    entries[i].size = sizeof(std::uint32_t);
  }
  VkSpecializationInfo spec{};
  spec.mapEntryCount = static_cast<std::uint32_t>(entries.size());
  spec.pMapEntries = entries.data();
  spec.dataSize = desc_.specialization.size() * sizeof(std::uint32_t);
  spec.pData = desc_.specialization.data();

  VkComputePipelineCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  info.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  check(vkCreateComputePipelines(device, context.pipeline_cache(), 1, &info, nullptr, &pipeline),
        ("vkCreateComputePipelines(" + desc_.shader + ")").c_str());
  pipeline_ = UniquePipeline(device, pipeline);
}

}  // namespace matchboost::vk
