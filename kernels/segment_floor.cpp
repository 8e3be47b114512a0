#include "stepmap/kernels/segment_floor.h"

#include <cmath>

#include "stepmap/kernels/body_boxes.h"
#include "stepmap/kernels/mask_layer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/shaders/layouts/camera_path.h"
#include "stepmap/shaders/segment_floor.spv.h"

namespace stepmap::kernels {

static_assert(kMaxColourClasses == STEPMAP_MAX_COLOUR_CLASSES,
              "the segmentation's class table has a bit for every colour class");

Result<SegmentFloorKernel> SegmentFloorKernel::create(const vk::Context& ctx,
                                                      DeviceFloorMosaic& mosaic,
                                                      float body_margin) {
  if (!mosaic.classified()) {
    return make_error(
        "segmentation: the mosaic has no colour classes (DeviceFloorMosaic::create takes 1 to " +
        std::to_string(kMaxColourClasses) + "), so the warp writes no class layer");
  }
  if (!(body_margin >= 0 && std::isfinite(body_margin)))
    return make_error("segmentation: the body margin must be finite and >= 0");
  SegmentFloorKernel k;
  k.grid_ = mosaic.grid();
  k.body_margin_ = body_margin;
  const GridSpec& g = k.grid_;
  // The segmentation reads the mosaic's class layer as a texel buffer of 16 cells a texel.
  const VkDeviceSize texels = VkDeviceSize{class_layer_row_words(g.width)} * g.height / 4;
  if (texels > ctx.snapshot().max_texel_buffer_elements) {
    return make_error("segmentation: a " + std::to_string(g.width) + "x" +
                      std::to_string(g.height) + " mosaic needs " + std::to_string(texels) +
                      " texel-buffer elements; the device allows " +
                      std::to_string(ctx.snapshot().max_texel_buffer_elements));
  }
  auto make = [&](VkDeviceSize bytes, vk::HostAccess access) {
    return vk::StorageBuffer::create(ctx, bytes, access);
  };
  auto boxes = make(kMaxRobotBoxes * sizeof(layouts::BodyBoxGpu), vk::HostAccess::Write);
  // A byte a cell, laid out as the class layer (shaders/segment_floor.comp).
  auto segment =
      make(VkDeviceSize{class_layer_row_words(g.width)} * 4 * g.height, vk::HostAccess::Read);
  const VkDeviceSize mask_bytes = VkDeviceSize{mask_words_per_row(g.width)} * g.height * 4;
  auto mask = make(mask_bytes, vk::HostAccess::Read);
  auto seen = make(mask_bytes, vk::HostAccess::None);
  for (auto* r : {&boxes, &segment, &mask, &seen}) {
    if (!*r) return r->error();
  }
  k.boxes_ = std::move(*boxes);
  k.segment_ = std::move(*segment);
  k.mask_ = std::move(*mask);
  k.seen_bits_ = std::move(*seen);
  auto class_view = vk::BufferView::create(ctx, mosaic.class_layer().handle(),
                                           VK_FORMAT_R32G32B32A32_UINT, texels * 16);
  if (!class_view) return class_view.error();
  k.class_layer_view_ = std::move(*class_view);

  vk::PipelineDesc desc;
  desc.name = "segment_floor";
  desc.spirv = segment_floor_spv;
  desc.bindings.assign(STEPMAP_SEGMENT_FLOOR_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.bindings[STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER] = vk::BindingKind::UniformTexelBuffer;
  desc.push_constant_bytes = sizeof(layouts::SegmentFloorPush);
  desc.specialization.assign(STEPMAP_SEGMENT_FLOOR_CONSTANTS, 0u);
  desc.specialization[STEPMAP_SEGMENT_FLOOR_CONST_GROUP_X] = kMaskGroupX;
  desc.specialization[STEPMAP_SEGMENT_FLOOR_CONST_GROUP_Y] = kMaskGroupY;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  std::array<vk::BindingResource, STEPMAP_SEGMENT_FLOOR_BINDINGS> res{};
  res[STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER] = {VK_NULL_HANDLE, k.class_layer_view_.handle()};
  res[STEPMAP_SEGMENT_FLOOR_BINDING_BOXES] = {k.boxes_.handle(), VK_NULL_HANDLE};
  res[STEPMAP_SEGMENT_FLOOR_BINDING_SEGMENT] = {k.segment_.handle(), VK_NULL_HANDLE};
  res[STEPMAP_SEGMENT_FLOOR_BINDING_MASK] = {k.mask_.handle(), VK_NULL_HANDLE};
  res[STEPMAP_SEGMENT_FLOOR_BINDING_SEEN] = {k.seen_bits_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(res);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status SegmentFloorKernel::record(vk::FrameRecorder& frame, std::span<const BodyBox> body) {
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
  if (!body.empty()) {
    const auto packed = pack_body_boxes(body, body_margin_);
    STEPMAP_TRY(frame.upload(boxes_, std::as_bytes(std::span(packed))));
  }
  const std::uint32_t words_per_row = mask_words_per_row(grid_.width);
  layouts::SegmentFloorPush sp{};
  sp.grid = {static_cast<float>(grid_.x0), static_cast<float>(grid_.y0),
             static_cast<float>(grid_.resolution), 0.0f};
  sp.size = {grid_.width, grid_.height, 0u, 0u};
  sp.body = {static_cast<std::uint32_t>(body.size()), words_per_row, 0u, 0u};
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&sp, 1)),
                        group_count(words_per_row, kMaskGroupX),
                        group_count(grid_.height, kMaskGroupY));
}

Status SegmentFloorKernel::record_clear(vk::FrameRecorder& frame) {
  static_assert(STEPMAP_SEGMENT_UNSEEN == 0u, "a zero fill leaves every cell unseen");
  STEPMAP_TRY(frame.fill(segment_, 0u));
  STEPMAP_TRY(frame.fill(mask_, 0u));
  return frame.fill(seen_bits_, 0u);
}

Status SegmentFloorKernel::record_download_mask(vk::FrameRecorder& frame) {
  return frame.download(mask_);
}

Status SegmentFloorKernel::record_download_segment(vk::FrameRecorder& frame) {
  return frame.download(segment_);
}

std::vector<std::uint32_t> SegmentFloorKernel::mask_words() {
  return mask_.read_words(std::size_t{mask_words_per_row(grid_.width)} * grid_.height);
}

std::vector<std::uint32_t> SegmentFloorKernel::segment() {
  return bytes_per_cell(segment_.host_bytes(), std::size_t{class_layer_row_words(grid_.width)} * 4,
                        grid_);
}

}  // namespace stepmap::kernels
