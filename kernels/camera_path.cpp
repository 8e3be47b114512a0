#include "kernels/camera_path.h"

#include <cstring>

#include "kernels/body_boxes.h"
#include "runtime/context.h"
#include "shaders/layouts/camera_path.h"
#include "shaders/morph_mask.spv.h"
#include "shaders/occupancy_from_mask.spv.h"
#include "shaders/segment_floor.spv.h"

namespace stepmap::kernels {

namespace {

static_assert(kMaxColourClasses == STEPMAP_MAX_COLOUR_CLASSES,
              "the segmentation's class table has a bit for every colour class");

// 16 x 4 cells per workgroup: 64 invocations, 8 llvmpipe lanes x 8 (any GPU's warp divides it).
constexpr std::uint32_t kGroupX = 16, kGroupY = 4;

std::uint32_t groups(std::uint32_t n, std::uint32_t per) {
  return std::max(1u, (n + per - 1) / per);
}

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

Result<SegmentationKernels> SegmentationKernels::create(const vk::Context& ctx,
                                                        DeviceFloorMosaic& mosaic,
                                                        const GridSpec& occupancy_grid,
                                                        const SegmentationOptions& options) {
  if (!mosaic.classified()) {
    return make_error(
        "segmentation: the mosaic has no colour classes (DeviceFloorMosaic::create takes 1 to " +
        std::to_string(kMaxColourClasses) + "), so the warp writes no class layer");
  }
  if (options.open_x == 0 || options.open_y == 0 || options.open_x > 63 || options.open_y > 63) {
    return make_error("segmentation: the opening's rectangle must be 1 .. 63 cells a side");
  }
  if (!(options.body_margin >= 0 && std::isfinite(options.body_margin))) {
    return make_error("segmentation: the body margin must be finite and >= 0");
  }
  STEPMAP_TRY(validate(occupancy_grid));
  SegmentationKernels k;
  k.grid_ = mosaic.grid();
  k.occupancy_grid_ = occupancy_grid;
  k.options_ = options;
  auto make = [&](VkDeviceSize bytes, vk::HostAccess access) {
    return vk::StorageBuffer::create(ctx, bytes, access);
  };
  auto boxes = make(kMaxRobotBoxes * sizeof(layouts::BodyBoxGpu), vk::HostAccess::Write);
  k.words_per_row_ = (k.grid_.width + 31) / 32;
  // The segmentation reads the mosaic's class layer as a texel buffer of 16 cells a texel.
  const VkDeviceSize texels =
      VkDeviceSize{class_layer_row_words(k.grid_.width)} * k.grid_.height / 4;
  if (texels > ctx.snapshot().max_texel_buffer_elements) {
    return make_error("segmentation: a " + std::to_string(k.grid_.width) + "x" +
                      std::to_string(k.grid_.height) + " mosaic needs " + std::to_string(texels) +
                      " texel-buffer elements; the device allows " +
                      std::to_string(ctx.snapshot().max_texel_buffer_elements));
  }
  // A byte a cell, laid out as the class layer (shaders/segment_floor.comp).
  auto segment = make(VkDeviceSize{class_layer_row_words(k.grid_.width)} * 4 * k.grid_.height,
                      vk::HostAccess::Read);
  const VkDeviceSize mask_bytes = VkDeviceSize{k.words_per_row_} * k.grid_.height * 4;
  auto a = make(mask_bytes, vk::HostAccess::Read);
  auto b = make(mask_bytes, vk::HostAccess::None);
  auto seen = make(mask_bytes, vk::HostAccess::None);
  const CellCover cover = cell_cover(k.grid_, occupancy_grid);
  for (const auto& c : cover.columns) k.cover_words_.insert(k.cover_words_.end(), {c[0], c[1]});
  for (const auto& r : cover.rows) k.cover_words_.insert(k.cover_words_.end(), {r[0], r[1]});
  auto cover_buffer = make(k.cover_words_.size() * 4, vk::HostAccess::Write);
  k.occupancy_is_mosaic_grid_ = cover_is_identity(cover, k.grid_);
  // Bytes a row: the dilation writes 32 cells per mask word, occupancy_from_mask.comp 4 a word.
  k.occupancy_pitch_ =
      k.occupancy_is_mosaic_grid_ ? k.words_per_row_ * 32 : (occupancy_grid.width + 3) & ~3u;
  auto occupancy =
      make(VkDeviceSize{k.occupancy_pitch_} * occupancy_grid.height, vk::HostAccess::Read);
  for (auto* r : {&boxes, &segment, &a, &b, &seen, &cover_buffer, &occupancy}) {
    if (!*r) return r->error();
  }
  k.boxes_ = std::move(*boxes);
  k.segment_ = std::move(*segment);
  k.mask_a_ = std::move(*a);
  k.mask_b_ = std::move(*b);
  k.seen_bits_ = std::move(*seen);
  k.cover_ = std::move(*cover_buffer);
  k.occupancy_ = std::move(*occupancy);
  auto class_view = vk::BufferView::create(ctx, mosaic.class_layer().handle(),
                                           VK_FORMAT_R32G32B32A32_UINT, texels * 16);
  if (!class_view) return class_view.error();
  k.class_layer_view_ = std::move(*class_view);

  // Each of the three: storage buffers but for the texel bindings named, the workgroup shape at
  // its constants' ids (shaders/layouts/camera_path.h).
  struct Ids {
    std::uint32_t bindings, group_x, group_y, constants;
  };
  auto pipeline = [&](const char* name, std::span<const std::uint32_t> spirv, Ids ids,
                      std::initializer_list<std::uint32_t> texel_bindings, std::uint32_t push,
                      std::uint32_t sets) {
    vk::PipelineDesc desc;
    desc.name = name;
    desc.spirv = spirv;
    desc.bindings.assign(ids.bindings, vk::BindingKind::StorageBuffer);
    for (const std::uint32_t t : texel_bindings) desc.bindings[t] = vk::BindingKind::UniformTexelBuffer;
    desc.push_constant_bytes = push;
    desc.specialization.assign(ids.constants, 0u);
    desc.specialization[ids.group_x] = kGroupX;
    desc.specialization[ids.group_y] = kGroupY;
    desc.max_descriptor_sets = sets;
    return vk::ComputePipeline::create(ctx, desc);
  };
  auto sp =
      pipeline("segment_floor", segment_floor_spv,
               {STEPMAP_SEGMENT_FLOOR_BINDINGS, STEPMAP_SEGMENT_FLOOR_CONST_GROUP_X,
                STEPMAP_SEGMENT_FLOOR_CONST_GROUP_Y, STEPMAP_SEGMENT_FLOOR_CONSTANTS},
               {STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER}, sizeof(layouts::SegmentFloorPush), 1);
  auto mp = pipeline("morph_mask", morph_mask_spv,
                     {STEPMAP_MORPH_MASK_BINDINGS, STEPMAP_MORPH_MASK_CONST_GROUP_X,
                      STEPMAP_MORPH_MASK_CONST_GROUP_Y, STEPMAP_MORPH_MASK_CONSTANTS},
                     {}, sizeof(layouts::MorphMaskPush), 2);
  auto op = pipeline("occupancy_from_mask", occupancy_from_mask_spv,
                     {STEPMAP_OCCUPANCY_BINDINGS, STEPMAP_OCCUPANCY_CONST_GROUP_X,
                      STEPMAP_OCCUPANCY_CONST_GROUP_Y, STEPMAP_OCCUPANCY_CONSTANTS},
                     {}, sizeof(layouts::OccupancyPush), 1);
  if (!sp) return sp.error();
  if (!mp) return mp.error();
  if (!op) return op.error();
  k.segment_pipeline_ = std::move(*sp);
  k.morph_pipeline_ = std::move(*mp);
  k.occupancy_pipeline_ = std::move(*op);
  std::array<vk::BindingResource, STEPMAP_SEGMENT_FLOOR_BINDINGS> seg_res{};
  seg_res[STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER] = {VK_NULL_HANDLE,
                                                        k.class_layer_view_.handle()};
  seg_res[STEPMAP_SEGMENT_FLOOR_BINDING_BOXES] = {k.boxes_.handle(), VK_NULL_HANDLE};
  seg_res[STEPMAP_SEGMENT_FLOOR_BINDING_SEGMENT] = {k.segment_.handle(), VK_NULL_HANDLE};
  seg_res[STEPMAP_SEGMENT_FLOOR_BINDING_MASK] = {k.mask_a_.handle(), VK_NULL_HANDLE};
  seg_res[STEPMAP_SEGMENT_FLOOR_BINDING_SEEN] = {k.seen_bits_.handle(), VK_NULL_HANDLE};
  auto seg_set = k.segment_pipeline_.bind(seg_res);
  if (!seg_set) return seg_set.error();
  k.segment_set_ = *seg_set;
  // The segmentation packs into A; A -> B (erode) -> A (dilate, and the occupancy grid when it is
  // the mosaic's).
  VkBuffer chain[3] = {k.mask_a_.handle(), k.mask_b_.handle(), k.mask_a_.handle()};
  for (int p = 0; p < 2; ++p) {
    std::array<vk::BindingResource, STEPMAP_MORPH_MASK_BINDINGS> res{};
    res[STEPMAP_MORPH_MASK_BINDING_SOURCE] = {chain[p], VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_DESTINATION] = {chain[p + 1], VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_SEEN] = {k.seen_bits_.handle(), VK_NULL_HANDLE};
    res[STEPMAP_MORPH_MASK_BINDING_OCCUPANCY] = {k.occupancy_.handle(), VK_NULL_HANDLE};
    auto set = k.morph_pipeline_.bind(res);
    if (!set) return set.error();
    k.morph_sets_[p] = *set;
  }
  std::array<vk::BindingResource, STEPMAP_OCCUPANCY_BINDINGS> occ_res{};
  occ_res[STEPMAP_OCCUPANCY_BINDING_MASK] = {k.mask_a_.handle(), VK_NULL_HANDLE};
  occ_res[STEPMAP_OCCUPANCY_BINDING_SEEN] = {k.seen_bits_.handle(), VK_NULL_HANDLE};
  occ_res[STEPMAP_OCCUPANCY_BINDING_COVER] = {k.cover_.handle(), VK_NULL_HANDLE};
  occ_res[STEPMAP_OCCUPANCY_BINDING_OCCUPANCY] = {k.occupancy_.handle(), VK_NULL_HANDLE};
  auto occ_set = k.occupancy_pipeline_.bind(occ_res);
  if (!occ_set) return occ_set.error();
  k.occupancy_set_ = *occ_set;
  return k;
}

Status SegmentationKernels::record(vk::FrameRecorder& frame, std::span<const BodyBox> body) {
  if (body.size() > kMaxRobotBoxes) {
    return make_error("segmentation: " + std::to_string(body.size()) + " robot boxes (at most " +
                      std::to_string(kMaxRobotBoxes) + ")");
  }
  for (const BodyBox& b : body) {
    STEPMAP_TRY(validate_pose(b.T_world_box, "segmentation: a robot box"));
    if (!(b.size.allFinite() && b.size.minCoeff() >= 0)) {
      return make_error("segmentation: a robot box with a negative or non-finite size");
    }
  }
  if (!tables_uploaded_) {
    // Fixed for the kernels' life: uploaded with the first frame.
    STEPMAP_TRY(frame.upload(cover_, std::as_bytes(std::span(cover_words_))));
    tables_uploaded_ = true;
    frame.on_discard([this] { tables_uploaded_ = false; });
  }
  if (!body.empty()) {
    const auto packed = pack_body_boxes(body, options_.body_margin);
    STEPMAP_TRY(frame.upload(boxes_, std::as_bytes(std::span(packed))));
  }
  layouts::SegmentFloorPush sp{};
  sp.grid = {static_cast<float>(grid_.x0), static_cast<float>(grid_.y0),
             static_cast<float>(grid_.resolution), 0.0f};
  sp.size = {grid_.width, grid_.height, 0u, 0u};
  sp.body = {static_cast<std::uint32_t>(body.size()), words_per_row_, 0u, 0u};
  const std::uint32_t wx = groups(words_per_row_, kGroupX), gy = groups(grid_.height, kGroupY);
  STEPMAP_TRY(
      frame.dispatch(segment_pipeline_, segment_set_, std::as_bytes(std::span(&sp, 1)), wx, gy));
  for (std::uint32_t pass = 0; pass < 2; ++pass) {
    layouts::MorphMaskPush mp{};
    const bool dilate = pass == 1;
    mp.size = {grid_.width, grid_.height, options_.open_x, pass};
    mp.rows = {words_per_row_, options_.open_y, dilate && occupancy_is_mosaic_grid_ ? 1u : 0u, 0u};
    STEPMAP_TRY(frame.dispatch(morph_pipeline_, morph_sets_[pass], std::as_bytes(std::span(&mp, 1)),
                               wx, gy));
  }
  if (occupancy_is_mosaic_grid_) return {};  // the dilation wrote it
  layouts::OccupancyPush op{};
  op.size = {grid_.width, grid_.height, occupancy_grid_.width, occupancy_grid_.height};
  return frame.dispatch(occupancy_pipeline_, occupancy_set_, std::as_bytes(std::span(&op, 1)),
                        groups(groups(occupancy_grid_.width, 4), kGroupX),
                        groups(occupancy_grid_.height, kGroupY));
}

Status SegmentationKernels::record_download(vk::FrameRecorder& frame, bool segment_too) {
  STEPMAP_TRY(frame.download(mask_a_));
  if (segment_too) STEPMAP_TRY(frame.download(segment_));
  return frame.download(occupancy_);
}

std::vector<std::uint32_t> SegmentationKernels::mask() {
  const std::vector<std::uint32_t> words = mask_words();
  std::vector<std::uint32_t> cells(grid_.cell_count());
  for (std::uint32_t j = 0; j < grid_.height; ++j) {
    for (std::uint32_t i = 0; i < grid_.width; ++i) {
      cells[grid_.index(i, j)] = (words[std::size_t{j} * words_per_row_ + i / 32] >> (i % 32)) & 1u;
    }
  }
  return cells;
}
std::vector<std::uint32_t> SegmentationKernels::mask_words() {
  return mask_a_.read_words(std::size_t{words_per_row_} * grid_.height);
}
std::vector<std::uint32_t> SegmentationKernels::segment() {
  return bytes_per_cell(segment_.host_bytes(), std::size_t{class_layer_row_words(grid_.width)} * 4,
                        grid_);
}
std::vector<std::uint32_t> SegmentationKernels::occupancy_values() {
  return bytes_per_cell(occupancy_.host_bytes(), occupancy_pitch_, occupancy_grid_);
}

OccupancyGrid SegmentationKernels::occupancy() {
  return occupancy_from_values(occupancy_grid_, occupancy_values());
}

}  // namespace stepmap::kernels
