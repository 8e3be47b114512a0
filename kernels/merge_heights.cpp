#include "stepmap/kernels/merge_heights.h"

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/merge_heights.spv.h"

namespace stepmap::kernels {

Result<MergeHeightsKernel> MergeHeightsKernel::create(const vk::Context& ctx,
                                                      ScatterMaxKernel& frame_grid,
                                                      DeviceHeightMap& map) {
  const GridSpec& a = frame_grid.grid();
  const GridSpec& b = map.grid();
  if (a.width != b.width || a.height != b.height || a.x0 != b.x0 || a.y0 != b.y0 ||
      a.resolution != b.resolution) {
    return make_error("merge heights: the frame grid and the map must share one GridSpec");
  }
  MergeHeightsKernel k;
  k.cells_ = static_cast<std::uint32_t>(b.cell_count());
  k.native_float_ = frame_grid.path() == ScatterPath::NativeFloat;
  vk::PipelineDesc desc;
  desc.name = "merge_heights";
  desc.spirv = std::span<const std::uint32_t>(merge_heights_spv);
  desc.bindings.assign(STEPMAP_MERGE_HEIGHTS_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::MergeHeightsPush);
  desc.specialization.assign(STEPMAP_MERGE_HEIGHTS_CONSTANTS, 0u);
  desc.specialization[STEPMAP_MERGE_HEIGHTS_CONST_WORKGROUP] = kDepthWorkgroup;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_MERGE_HEIGHTS_BINDINGS> resources{};
  resources[STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_HEIGHTS] = {frame_grid.heights_buffer().handle(),
                                                            VK_NULL_HANDLE};
  resources[STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_COUNTS] = {frame_grid.counts_buffer().handle(),
                                                           VK_NULL_HANDLE};
  resources[STEPMAP_MERGE_HEIGHTS_BINDING_HEIGHTS] = {map.heights().handle(), VK_NULL_HANDLE};
  resources[STEPMAP_MERGE_HEIGHTS_BINDING_COUNTS] = {map.counts().handle(), VK_NULL_HANDLE};
  resources[STEPMAP_MERGE_HEIGHTS_BINDING_LAST_SEEN] = {map.last_seen().handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status MergeHeightsKernel::record(vk::FrameRecorder& frame, std::uint32_t frame_index,
                                  bool cumulative_max) {
  if (frame_index == kNeverSeen)
    return make_error("merge heights: frame index 0xFFFFFFFF is reserved");
  const layouts::MergeHeightsPush push{
      {cells_, frame_index, cumulative_max ? 1u : 0u, native_float_ ? 1u : 0u}};
  const std::uint32_t per_group = kDepthWorkgroup * kCellsPerMergeInvocation;
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)),
                        (cells_ + per_group - 1) / per_group, 1);
}

}  // namespace stepmap::kernels
