#include "stepmap/kernels/morph_mask.h"

#include "stepmap/kernels/mask_layer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/shaders/layouts/camera_path.h"
#include "stepmap/shaders/morph_mask.spv.h"

namespace stepmap::kernels {

Result<MorphMaskKernel> MorphMaskKernel::create(const vk::Context& ctx, const GridSpec& grid,
                                                vk::StorageBuffer& mask,
                                                vk::StorageBuffer& seen_bits,
                                                vk::StorageBuffer& occupancy, std::uint32_t open_x,
                                                std::uint32_t open_y) {
  if (open_x == 0 || open_y == 0 || open_x > 63 || open_y > 63)
    return make_error("segmentation: the opening's rectangle must be 1 .. 63 cells a side");
  STEPMAP_TRY(validate(grid));
  MorphMaskKernel k;
  k.grid_ = grid;
  k.open_x_ = open_x;
  k.open_y_ = open_y;
  auto scratch = vk::StorageBuffer::create(
      ctx, VkDeviceSize{mask_words_per_row(grid.width)} * grid.height * 4, vk::HostAccess::None);
  if (!scratch) return scratch.error();
  k.scratch_ = std::move(*scratch);
  vk::PipelineDesc desc;
  desc.name = "morph_mask";
  desc.spirv = morph_mask_spv;
  desc.bindings.assign(STEPMAP_MORPH_MASK_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.push_constant_bytes = sizeof(layouts::MorphMaskPush);
  desc.specialization.assign(STEPMAP_MORPH_MASK_CONSTANTS, 0u);
  desc.specialization[STEPMAP_MORPH_MASK_CONST_GROUP_X] = kMaskGroupX;
  desc.specialization[STEPMAP_MORPH_MASK_CONST_GROUP_Y] = kMaskGroupY;
  desc.max_descriptor_sets = 2;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  // The mask -> scratch (erode) -> the mask (dilate, and the occupancy grid when asked).
  const VkBuffer chain[3] = {mask.handle(), k.scratch_.handle(), mask.handle()};
  for (int p = 0; p < 2; ++p) {
    std::array<vk::BindingResource, STEPMAP_MORPH_MASK_BINDINGS> res{};
    res[STEPMAP_MORPH_MASK_BINDING_SOURCE] = {chain[p], VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_DESTINATION] = {chain[p + 1], VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_SEEN] = {seen_bits.handle(), VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_OCCUPANCY] = {occupancy.handle(), VK_NULL_HANDLE};
    auto set = k.pipeline_.bind(res);
    if (!set) return set.error();
    k.sets_[p] = *set;
  }
  return k;
}

Status MorphMaskKernel::record(vk::FrameRecorder& frame, bool write_occupancy) {
  const std::uint32_t words_per_row = mask_words_per_row(grid_.width);
  for (std::uint32_t pass = 0; pass < 2; ++pass) {
    layouts::MorphMaskPush mp{};
    const bool dilate = pass == 1;
    mp.size = {grid_.width, grid_.height, open_x_, pass};
    mp.rows = {words_per_row, open_y_, dilate && write_occupancy ? 1u : 0u, 0u};
    STEPMAP_TRY(frame.dispatch(pipeline_, sets_[pass], std::as_bytes(std::span(&mp, 1)),
                               group_count(words_per_row, kMaskGroupX),
                               group_count(grid_.height, kMaskGroupY)));
  }
  return ok_status();
}

}  // namespace stepmap::kernels
