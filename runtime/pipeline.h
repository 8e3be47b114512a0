#pragma once
// A compute pipeline built from SPIR-V embedded at build time: its shader module, a descriptor set
// layout of buffers at bindings 0..n-1, one push-constant range, and specialization
// constants (workgroup size, cells per invocation) chosen by the kernel from the device snapshot.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/handle.h"

namespace stepmap::vk {

class Context;

// What a binding of set 0 holds. Uniform texel buffers exist for read-mostly inputs: on llvmpipe
// a texelFetch is a SIMD gather, while every storage-buffer access is a scalar per-lane loop.
enum class BindingKind { StorageBuffer, UniformTexelBuffer };

// A resource for one binding: a buffer (storage) or a buffer view (texel buffer).
struct BindingResource {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkBufferView view = VK_NULL_HANDLE;
};

struct PipelineDesc {
  std::string name;                           // for errors and timing labels
  std::span<const std::uint32_t> spirv;       // the embedded words
  std::vector<BindingKind> bindings;          // set 0, bindings 0..n-1
  std::uint32_t push_constant_bytes = 0;      // one range, compute stage
  std::vector<std::uint32_t> specialization;  // constant_id i = specialization[i]
  std::uint32_t max_descriptor_sets = 4;      // sets this pipeline can hand out
};

class ComputePipeline {
 public:
  static Result<ComputePipeline> create(const Context& ctx, const PipelineDesc& desc);

  // A descriptor set binding `resources` (whole buffers, or views) to bindings 0..n-1, valid for
  // this pipeline's lifetime.
  Result<VkDescriptorSet> bind(std::span<const BindingResource> resources);

  VkPipeline handle() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  std::uint32_t push_constant_bytes() const { return push_bytes_; }
  const std::string& name() const { return name_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  DeviceHandle<VkShaderModule> module_;
  DeviceHandle<VkDescriptorSetLayout> set_layout_;
  DeviceHandle<VkPipelineLayout> layout_;
  DeviceHandle<VkPipeline> pipeline_;
  DeviceHandle<VkDescriptorPool> pool_;  // frees the sets it handed out
  std::vector<BindingKind> bindings_;
  std::uint32_t push_bytes_ = 0;
  std::string name_;
};

}  // namespace stepmap::vk
