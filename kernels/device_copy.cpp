#include "stepmap/kernels/device_copy.h"

#include <algorithm>
#include <array>
#include <limits>
#include <string>

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/device_copy.spv.h"

namespace stepmap::kernels {

Result<DeviceCopyKernel> DeviceCopyKernel::create(const vk::Context& ctx,
                                                  const vk::StorageBuffer& src,
                                                  const vk::StorageBuffer& dst,
                                                  std::uint64_t words) {
  if (words == 0 || words > std::numeric_limits<std::uint32_t>::max())
    return make_error("device copy: " + std::to_string(words) + " words is outside [1, 2^32)");
  // The shader addresses the buffers as 16-byte blocks, the last one partly copied: both must
  // hold whole blocks as far as the copy goes.
  const std::uint64_t whole = (words + 3) / 4 * 16;
  if (src.size() < whole || dst.size() < whole) {
    return make_error("device copy: " + std::to_string(words) + " words need buffers of " +
                      std::to_string(whole) + " bytes (whole 16-byte blocks); these hold " +
                      std::to_string(src.size()) + " and " + std::to_string(dst.size()));
  }
  DeviceCopyKernel k;
  k.words_ = words;
  // One invocation per 16-byte block (at least one group), as many groups as the device allows.
  const std::uint64_t blocks = std::max<std::uint64_t>(1, words / 4);
  const std::uint64_t wanted = (blocks + kDeviceCopyWorkgroup - 1) / kDeviceCopyWorkgroup;
  k.groups_ = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(wanted, ctx.snapshot().max_workgroup_count[0]));
  if (k.groups_ == 0) return make_error("device copy: the device allows no workgroups");
  vk::PipelineDesc desc;
  desc.name = "device_copy";
  desc.spirv = std::span<const std::uint32_t>(device_copy_spv);
  desc.bindings.assign(STEPMAP_DEVICE_COPY_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::DeviceCopyPush);
  desc.specialization.assign(STEPMAP_DEVICE_COPY_CONSTANTS, 0u);
  desc.specialization[STEPMAP_DEVICE_COPY_CONST_WORKGROUP] = kDeviceCopyWorkgroup;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_DEVICE_COPY_BINDINGS> resources{};
  resources[STEPMAP_DEVICE_COPY_BINDING_SOURCE] = {src.handle(), VK_NULL_HANDLE};
  resources[STEPMAP_DEVICE_COPY_BINDING_DESTINATION] = {dst.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status DeviceCopyKernel::record(vk::FrameRecorder& frame) {
  const layouts::DeviceCopyPush push{
      {static_cast<std::uint32_t>(words_), groups_ * kDeviceCopyWorkgroup, 0u, 0u}};
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)), groups_, 1);
}

}  // namespace stepmap::kernels
