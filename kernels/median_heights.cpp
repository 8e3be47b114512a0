#include "stepmap/kernels/median_heights.h"

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/median_heights.spv.h"

namespace stepmap::kernels {

Result<MedianHeightsKernel> MedianHeightsKernel::create(const vk::Context& ctx,
                                                        DeviceHeightMap& map) {
  MedianHeightsKernel k;
  k.grid_ = map.grid();
  vk::PipelineDesc desc;
  desc.name = "median_heights";
  desc.spirv = std::span<const std::uint32_t>(median_heights_spv);
  desc.bindings.assign(STEPMAP_MEDIAN_HEIGHTS_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::MedianHeightsPush);
  desc.specialization.assign(STEPMAP_MEDIAN_HEIGHTS_CONSTANTS, 0u);
  desc.specialization[STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_X] = 8u;
  desc.specialization[STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_Y] = 8u;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  auto filtered =
      vk::StorageBuffer::create(ctx, VkDeviceSize{k.grid_.cell_count()} * 4, vk::HostAccess::Read);
  if (!filtered) return filtered.error();
  k.filtered_ = std::move(*filtered);
  std::array<vk::BindingResource, STEPMAP_MEDIAN_HEIGHTS_BINDINGS> resources{};
  resources[STEPMAP_MEDIAN_HEIGHTS_BINDING_SOURCE] = {map.heights().handle(), VK_NULL_HANDLE};
  resources[STEPMAP_MEDIAN_HEIGHTS_BINDING_TARGET] = {k.filtered_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status MedianHeightsKernel::record(vk::FrameRecorder& frame, std::uint32_t radius,
                                   std::uint32_t min_known) {
  if (radius != 1 && radius != 2) return make_error("median heights: radius 1 (3x3) or 2 (5x5)");
  const layouts::MedianHeightsPush push{{grid_.width, grid_.height, radius, min_known}};
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)), (grid_.width + 7) / 8,
                        (grid_.height + 7) / 8);
}

HeightMap MedianHeightsKernel::read_filtered() {
  return read_float_layer(grid_, filtered_);
}

}  // namespace stepmap::kernels
