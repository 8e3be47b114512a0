#include "stepmap/kernels/device_fma.h"

#include <array>
#include <cstring>
#include <string>

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/device_fma.spv.h"

namespace stepmap::kernels {

Result<DeviceFmaKernel> DeviceFmaKernel::create(const vk::Context& ctx, std::uint32_t invocations) {
  const std::uint64_t groups =
      (std::uint64_t{invocations} + kDeviceFmaWorkgroup - 1) / kDeviceFmaWorkgroup;
  if (invocations == 0 || groups > ctx.snapshot().max_workgroup_count[0]) {
    return make_error("device fma: " + std::to_string(invocations) +
                      " invocations is outside the device's workgroup count");
  }
  DeviceFmaKernel k;
  k.invocations_ = invocations;
  auto result = vk::StorageBuffer::create(ctx, VkDeviceSize{invocations} * 4, vk::HostAccess::Read);
  if (!result) return result.error();
  k.result_ = std::move(*result);
  vk::PipelineDesc desc;
  desc.name = "device_fma";
  desc.spirv = std::span<const std::uint32_t>(device_fma_spv);
  desc.bindings.assign(STEPMAP_DEVICE_FMA_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::DeviceFmaPush);
  desc.specialization.assign(STEPMAP_DEVICE_FMA_CONSTANTS, 0u);
  desc.specialization[STEPMAP_DEVICE_FMA_CONST_WORKGROUP] = kDeviceFmaWorkgroup;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_DEVICE_FMA_BINDINGS> resources{};
  resources[STEPMAP_DEVICE_FMA_BINDING_RESULT] = {k.result_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status DeviceFmaKernel::record(vk::FrameRecorder& frame, const FmaParams& params) {
  const layouts::DeviceFmaPush push{{invocations_, params.iterations, 0u, 0u},
                                    {params.m, params.c, params.seed_scale, 0.0f}};
  const auto groups = static_cast<std::uint32_t>(
      (std::uint64_t{invocations_} + kDeviceFmaWorkgroup - 1) / kDeviceFmaWorkgroup);
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)), groups, 1);
}

std::vector<float> DeviceFmaKernel::read() {
  std::vector<float> out(invocations_);
  const std::span<std::byte> bytes = result_.host_bytes();
  if (bytes.size() >= out.size() * 4) std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

}  // namespace stepmap::kernels
