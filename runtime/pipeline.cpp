#include "stepmap/runtime/pipeline.h"

#include "stepmap/runtime/context.h"
#include "stepmap/runtime/vk_check.h"

namespace stepmap::vk {

namespace {
VkDescriptorType descriptor_type(BindingKind kind) {
  return kind == BindingKind::UniformTexelBuffer ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                 : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

// The words the pipeline is made from: the context's replacement for its name, else its own.
Result<std::span<const std::uint32_t>> spirv_of(const Context& ctx, const PipelineDesc& desc) {
  const std::vector<std::uint32_t>* replaced = ctx.spirv_override(desc.name);
  const std::span<const std::uint32_t> spirv =
      replaced ? std::span<const std::uint32_t>(*replaced) : desc.spirv;
  if (spirv.empty() || spirv[0] != 0x07230203u) {
    return make_error(desc.name + (replaced ? ": the replacing" : ": embedded") +
                      " SPIR-V is empty or lacks the SPIR-V magic number");
  }
  return spirv;
}

}  // namespace

Result<ComputePipeline> ComputePipeline::create(const Context& ctx, const PipelineDesc& desc) {
  const auto spirv_words = spirv_of(ctx, desc);
  if (!spirv_words) return spirv_words.error();
  const std::span<const std::uint32_t> spirv = *spirv_words;
  if (desc.push_constant_bytes > ctx.snapshot().max_push_constants_bytes) {
    return make_error(desc.name + ": needs " + std::to_string(desc.push_constant_bytes) +
                      " bytes of push constants, the device offers " +
                      std::to_string(ctx.snapshot().max_push_constants_bytes));
  }
  ComputePipeline p;
  p.device_ = ctx.device();
  p.module_ = DeviceHandle<VkShaderModule>(p.device_, vkDestroyShaderModule);
  p.set_layout_ = DeviceHandle<VkDescriptorSetLayout>(p.device_, vkDestroyDescriptorSetLayout);
  p.layout_ = DeviceHandle<VkPipelineLayout>(p.device_, vkDestroyPipelineLayout);
  p.pipeline_ = DeviceHandle<VkPipeline>(p.device_, vkDestroyPipeline);
  p.pool_ = DeviceHandle<VkDescriptorPool>(p.device_, vkDestroyDescriptorPool);
  p.bindings_ = desc.bindings;
  p.push_bytes_ = desc.push_constant_bytes;
  p.name_ = desc.name;

  VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  module_info.codeSize = spirv.size_bytes();
  module_info.pCode = spirv.data();
  STEPMAP_VK_TRY(vkCreateShaderModule(p.device_, &module_info, nullptr, p.module_.out()));

  const std::uint32_t n = static_cast<std::uint32_t>(desc.bindings.size());
  std::vector<VkDescriptorSetLayoutBinding> bindings(n);
  std::uint32_t storage = 0, texel = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const bool is_storage = desc.bindings[i] == BindingKind::StorageBuffer;
    (is_storage ? storage : texel)++;
    bindings[i] = {i, descriptor_type(desc.bindings[i]), 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = n;
  set_info.pBindings = bindings.data();
  STEPMAP_VK_TRY(vkCreateDescriptorSetLayout(p.device_, &set_info, nullptr, p.set_layout_.out()));

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.push_constant_bytes};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  const VkDescriptorSetLayout set_layout = p.set_layout_.get();
  layout_info.pSetLayouts = &set_layout;
  layout_info.pushConstantRangeCount = desc.push_constant_bytes ? 1 : 0;
  layout_info.pPushConstantRanges = desc.push_constant_bytes ? &range : nullptr;
  STEPMAP_VK_TRY(vkCreatePipelineLayout(p.device_, &layout_info, nullptr, p.layout_.out()));

  std::vector<VkSpecializationMapEntry> entries(desc.specialization.size());
  for (std::uint32_t i = 0; i < entries.size(); ++i) {
    entries[i] = {i, static_cast<std::uint32_t>(i * sizeof(std::uint32_t)), sizeof(std::uint32_t)};
  }
  VkSpecializationInfo spec{static_cast<std::uint32_t>(entries.size()), entries.data(),
                            desc.specialization.size() * sizeof(std::uint32_t),
                            desc.specialization.data()};
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = p.module_.get();
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  info.layout = p.layout_.get();
  STEPMAP_VK_TRY(
      vkCreateComputePipelines(p.device_, VK_NULL_HANDLE, 1, &info, nullptr, p.pipeline_.out()));

  if (n > 0) {
    std::vector<VkDescriptorPoolSize> sizes;
    if (storage)
      sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, storage * desc.max_descriptor_sets});
    if (texel)
      sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, texel * desc.max_descriptor_sets});
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = desc.max_descriptor_sets;
    pool_info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
    pool_info.pPoolSizes = sizes.data();
    STEPMAP_VK_TRY(vkCreateDescriptorPool(p.device_, &pool_info, nullptr, p.pool_.out()));
  }
  return p;
}

Result<VkDescriptorSet> ComputePipeline::bind(std::span<const BindingResource> resources) {
  if (resources.size() != bindings_.size()) {
    return make_error(name_ + ": expects " + std::to_string(bindings_.size()) + " bindings, got " +
                      std::to_string(resources.size()));
  }
  for (std::size_t i = 0; i < resources.size(); ++i) {
    const bool texel = bindings_[i] == BindingKind::UniformTexelBuffer;
    if (texel ? resources[i].view == VK_NULL_HANDLE : resources[i].buffer == VK_NULL_HANDLE) {
      return make_error(name_ + ": binding " + std::to_string(i) + " needs a " +
                        (texel ? "buffer view" : "buffer"));
    }
  }
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  const VkDescriptorSetLayout set_layout = set_layout_.get();
  alloc.descriptorPool = pool_.get();
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &set_layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  STEPMAP_VK_TRY(vkAllocateDescriptorSets(device_, &alloc, &set));
  std::vector<VkDescriptorBufferInfo> infos(resources.size());
  std::vector<VkWriteDescriptorSet> writes(resources.size());
  for (std::size_t i = 0; i < resources.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = static_cast<std::uint32_t>(i);
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = descriptor_type(bindings_[i]);
    if (bindings_[i] == BindingKind::UniformTexelBuffer) {
      writes[i].pTexelBufferView = &resources[i].view;
    } else {
      infos[i] = {resources[i].buffer, 0, VK_WHOLE_SIZE};
      writes[i].pBufferInfo = &infos[i];
    }
  }
  vkUpdateDescriptorSets(device_, static_cast<std::uint32_t>(writes.size()), writes.data(), 0,
                         nullptr);
  return set;
}

}  // namespace stepmap::vk
