#include "stepmap/kernels/occupancy_from_mask.h"

#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/mask_layer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/shaders/layouts/camera_path.h"
#include "stepmap/shaders/occupancy_from_mask.spv.h"

namespace stepmap::kernels {

namespace {

// Whether every occupancy cell gathers exactly the mosaic cell under it: the occupancy grid is
// the mosaic's own.
bool cover_is_identity(const CellCover& cover, const GridSpec& mosaic) {
  if (cover.columns.size() != mosaic.width || cover.rows.size() != mosaic.height) return false;
  for (std::size_t i = 0; i < cover.columns.size(); ++i) {
    const auto c = static_cast<std::int32_t>(i);
    if (cover.columns[i][0] != c || cover.columns[i][1] != c) return false;
  }
  for (std::size_t j = 0; j < cover.rows.size(); ++j) {
    const auto r = static_cast<std::int32_t>(j);
    if (cover.rows[j][0] != r || cover.rows[j][1] != r) return false;
  }
  return true;
}

}  // namespace

Result<OccupancyFromMaskKernel> OccupancyFromMaskKernel::create(const vk::Context& ctx,
                                                                const GridSpec& mosaic_grid,
                                                                const GridSpec& occupancy_grid,
                                                                vk::StorageBuffer& mask,
                                                                vk::StorageBuffer& seen_bits) {
  STEPMAP_TRY(validate(mosaic_grid));
  STEPMAP_TRY(validate(occupancy_grid));
  OccupancyFromMaskKernel k;
  k.mosaic_grid_ = mosaic_grid;
  k.occupancy_grid_ = occupancy_grid;
  const CellCover cover = cell_cover(mosaic_grid, occupancy_grid);
  for (const auto& c : cover.columns) k.cover_words_.insert(k.cover_words_.end(), {c[0], c[1]});
  for (const auto& r : cover.rows) k.cover_words_.insert(k.cover_words_.end(), {r[0], r[1]});
  k.written_by_dilation_ = cover_is_identity(cover, mosaic_grid);
  // Bytes a row: the dilation writes 32 cells per mask word, occupancy_from_mask.comp 4 a word.
  k.pitch_ = k.written_by_dilation_ ? mask_words_per_row(mosaic_grid.width) * 32
                                    : (occupancy_grid.width + 3) & ~3u;
  auto cover_buffer =
      vk::StorageBuffer::create(ctx, k.cover_words_.size() * 4, vk::HostAccess::Write);
  auto occupancy = vk::StorageBuffer::create(ctx, VkDeviceSize{k.pitch_} * occupancy_grid.height,
                                             vk::HostAccess::Read);
  if (!cover_buffer) return cover_buffer.error();
  if (!occupancy) return occupancy.error();
  k.cover_ = std::move(*cover_buffer);
  k.occupancy_ = std::move(*occupancy);
  vk::PipelineDesc desc;
  desc.name = "occupancy_from_mask";
  desc.spirv = occupancy_from_mask_spv;
  desc.bindings.assign(STEPMAP_OCCUPANCY_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::OccupancyPush);
  desc.specialization.assign(STEPMAP_OCCUPANCY_CONSTANTS, 0u);
  desc.specialization[STEPMAP_OCCUPANCY_CONST_GROUP_X] = kMaskGroupX;
  desc.specialization[STEPMAP_OCCUPANCY_CONST_GROUP_Y] = kMaskGroupY;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_OCCUPANCY_BINDINGS> res{};
  res[STEPMAP_OCCUPANCY_BINDING_MASK] = {mask.handle(), VK_NULL_HANDLE};
  res[STEPMAP_OCCUPANCY_BINDING_SEEN] = {seen_bits.handle(), VK_NULL_HANDLE};
  res[STEPMAP_OCCUPANCY_BINDING_COVER] = {k.cover_.handle(), VK_NULL_HANDLE};
  res[STEPMAP_OCCUPANCY_BINDING_OCCUPANCY] = {k.occupancy_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(res);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status OccupancyFromMaskKernel::record(vk::FrameRecorder& frame) {
  if (!cover_uploaded_) {
    // Fixed for the kernel's life: uploaded with the first frame.
    STEPMAP_TRY(frame.upload(cover_, std::as_bytes(std::span(cover_words_))));
    cover_uploaded_ = true;
    frame.on_discard([this] { cover_uploaded_ = false; });
  }
  if (written_by_dilation_) return ok_status();
  layouts::OccupancyPush op{};
  op.size = {mosaic_grid_.width, mosaic_grid_.height, occupancy_grid_.width,
             occupancy_grid_.height};
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&op, 1)),
                        group_count(group_count(occupancy_grid_.width, 4), kMaskGroupX),
                        group_count(occupancy_grid_.height, kMaskGroupY));
}

std::vector<std::uint32_t> OccupancyFromMaskKernel::occupancy_values() {
  return bytes_per_cell(occupancy_.host_bytes(), pitch_, occupancy_grid_);
}

OccupancyGrid OccupancyFromMaskKernel::occupancy() {
  return occupancy_from_values(occupancy_grid_, occupancy_values());
}

}  // namespace stepmap::kernels
