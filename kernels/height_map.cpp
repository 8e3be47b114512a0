#include "kernels/height_map.h"

#include <cstring>

#include "runtime/context.h"
#include "shaders/median_heights.spv.h"
#include "shaders/merge_heights.spv.h"

namespace stepmap::kernels {

namespace {

constexpr std::uint32_t kQuietNaNBits = 0x7FC00000u;

HeightMap read_floats(const GridSpec& grid, vk::StorageBuffer& buffer) {
  HeightMap m = HeightMap::filled(grid, 0.0f);
  std::memcpy(m.height.data(), buffer.host_bytes().data(), m.height.size() * sizeof(float));
  return m;
}

}  // namespace

Result<DeviceHeightMap> DeviceHeightMap::create(const vk::Context& ctx, const GridSpec& grid) {
  STEPMAP_TRY(validate(grid));
  DeviceHeightMap m;
  m.grid_ = grid;
  const VkDeviceSize bytes = layer_bytes(grid);
  auto h = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  auto c = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  auto s = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!h) return h.error();
  if (!c) return c.error();
  if (!s) return s.error();
  m.heights_ = std::move(*h);
  m.counts_ = std::move(*c);
  m.last_seen_ = std::move(*s);
  return m;
}

Status DeviceHeightMap::record_clear(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.fill(heights_, kQuietNaNBits));
  STEPMAP_TRY(frame.fill(counts_, 0u));
  return frame.fill(last_seen_, kNeverSeen);
}

Status DeviceHeightMap::record_download(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.download(heights_));
  STEPMAP_TRY(frame.download(counts_));
  return frame.download(last_seen_);
}

HeightMap DeviceHeightMap::read_heights() {
  return read_floats(grid_, heights_);
}
std::vector<std::uint32_t> DeviceHeightMap::read_counts() {
  return counts_.read_words(grid_.cell_count());
}
std::vector<std::uint32_t> DeviceHeightMap::read_last_seen() {
  return last_seen_.read_words(grid_.cell_count());
}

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
  k.native_float_ = frame_grid.path() == vk::ScatterPath::NativeFloat;
  vk::PipelineDesc desc;
  desc.name = "merge_heights";
  desc.spirv = std::span<const std::uint32_t>(merge_heights_spv);
  desc.bindings = std::vector<vk::BindingKind>(5, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::MergeHeightsPush);
  desc.specialization = {kDepthWorkgroup};
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  const vk::BindingResource resources[] = {{frame_grid.heights_buffer().handle(), VK_NULL_HANDLE},
                                           {frame_grid.counts_buffer().handle(), VK_NULL_HANDLE},
                                           {map.heights().handle(), VK_NULL_HANDLE},
                                           {map.counts().handle(), VK_NULL_HANDLE},
                                           {map.last_seen().handle(), VK_NULL_HANDLE}};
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

Result<MedianHeightsKernel> MedianHeightsKernel::create(const vk::Context& ctx,
                                                        DeviceHeightMap& map) {
  MedianHeightsKernel k;
  k.grid_ = map.grid();
  vk::PipelineDesc desc;
  desc.name = "median_heights";
  desc.spirv = std::span<const std::uint32_t>(median_heights_spv);
  desc.bindings = {vk::BindingKind::StorageBuffer, vk::BindingKind::StorageBuffer};
  desc.push_constant_bytes = sizeof(layouts::MedianHeightsPush);
  desc.specialization = {8u, 8u};
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  auto filtered =
      vk::StorageBuffer::create(ctx, VkDeviceSize{k.grid_.cell_count()} * 4, vk::HostAccess::Read);
  if (!filtered) return filtered.error();
  k.filtered_ = std::move(*filtered);
  const vk::BindingResource resources[] = {{map.heights().handle(), VK_NULL_HANDLE},
                                           {k.filtered_.handle(), VK_NULL_HANDLE}};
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
  return read_floats(grid_, filtered_);
}

}  // namespace stepmap::kernels
