#include "stepmap/kernels/device_gather.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <string>

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/device_gather.spv.h"

namespace stepmap::kernels {

namespace {

// Why `table` cannot serve as a table of `words` texels on this device, or empty.
std::string table_problem(const vk::Context& ctx, const vk::StorageBuffer& table,
                          std::uint32_t words) {
  // The shader indexes texelFetch with an int: every index must fit one.
  const std::uint32_t most =
      std::min<std::uint32_t>(ctx.snapshot().max_texel_buffer_elements,
                              static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()));
  if (words == 0 || words > most) {
    return std::to_string(words) + " table words is outside [1, " + std::to_string(most) + "]";
  }
  if (table.size() < VkDeviceSize{words} * 4) {
    return std::to_string(words) + " table words do not fit the buffer (" +
           std::to_string(table.size()) + " bytes)";
  }
  if ((table.usage() & VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT) == 0)
    return "the table buffer was not created for uniform texel-buffer use";
  return {};
}

}  // namespace

Result<DeviceGatherKernel> DeviceGatherKernel::create(const vk::Context& ctx,
                                                      const vk::StorageBuffer& table,
                                                      std::uint32_t table_words,
                                                      std::uint32_t invocations) {
  const std::uint64_t groups =
      (std::uint64_t{invocations} + kDeviceGatherWorkgroup - 1) / kDeviceGatherWorkgroup;
  if (invocations == 0 || groups > ctx.snapshot().max_workgroup_count[0]) {
    return make_error("device gather: " + std::to_string(invocations) +
                      " invocations is outside the device's workgroup count");
  }
  if (const std::string why = table_problem(ctx, table, table_words); !why.empty())
    return make_error("device gather: " + why);
  DeviceGatherKernel k;
  k.invocations_ = invocations;
  k.table_words_ = table_words;
  auto view = vk::BufferView::create(ctx, table.handle(), VK_FORMAT_R32_UINT,
                                     VkDeviceSize{table_words} * 4);
  if (!view) return view.error();
  k.table_view_ = std::move(*view);
  auto result = vk::StorageBuffer::create(ctx, VkDeviceSize{invocations} * 4, vk::HostAccess::Read);
  if (!result) return result.error();
  k.result_ = std::move(*result);
  vk::PipelineDesc desc;
  desc.name = "device_gather";
  desc.spirv = std::span<const std::uint32_t>(device_gather_spv);
  desc.bindings.assign(STEPMAP_DEVICE_GATHER_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.bindings[STEPMAP_DEVICE_GATHER_BINDING_TABLE] = vk::BindingKind::UniformTexelBuffer;
  desc.push_constant_bytes = sizeof(layouts::DeviceGatherPush);
  desc.specialization.assign(STEPMAP_DEVICE_GATHER_CONSTANTS, 0u);
  desc.specialization[STEPMAP_DEVICE_GATHER_CONST_WORKGROUP] = kDeviceGatherWorkgroup;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_DEVICE_GATHER_BINDINGS> resources{};
  resources[STEPMAP_DEVICE_GATHER_BINDING_TABLE] = {VK_NULL_HANDLE, k.table_view_.handle()};
  resources[STEPMAP_DEVICE_GATHER_BINDING_RESULT] = {k.result_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status DeviceGatherKernel::record(vk::FrameRecorder& frame, std::uint32_t fetches_per_invocation,
                                  std::uint32_t seed) {
  const layouts::DeviceGatherPush push{{invocations_, fetches_per_invocation, table_words_, seed}};
  const auto groups = static_cast<std::uint32_t>(
      (std::uint64_t{invocations_} + kDeviceGatherWorkgroup - 1) / kDeviceGatherWorkgroup);
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)), groups, 1);
}

std::vector<std::uint32_t> DeviceGatherKernel::read() {
  std::vector<std::uint32_t> out(invocations_);
  const std::span<std::byte> bytes = result_.host_bytes();
  if (bytes.size() >= out.size() * 4) std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

}  // namespace stepmap::kernels
