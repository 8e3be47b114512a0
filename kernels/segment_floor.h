#pragma once
// Host wrapper of shaders/segment_floor.comp: the device mosaic's class layer (which the warp
// writes with the colours) to the segment layer (a byte a cell: unseen, floor or a colour class),
// the obstacle mask and the seen bits (kernels/mask_layer.h). Cells under the robot's boxes are
// floor whatever their colour. Same meaning as reference/segment_floor.h. Records into the
// caller's frame, after the warp. The mask it owns is what morph_mask opens in place.
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"

namespace stepmap::kernels {

class SegmentFloorKernel {
 public:
  static constexpr std::uint32_t kMaxRobotBoxes = 32;

  // The mosaic must have colour classes (DeviceFloorMosaic::create): the warp classifies each
  // colour it writes, and the segmentation reads those classes. `body_margin` grows the robot's
  // boxes whose floor is never obstacle.
  static Result<SegmentFloorKernel> create(const vk::Context& ctx, DeviceFloorMosaic& mosaic,
                                           float body_margin = 0.03f);

  // `body`: the robot's boxes this frame (up to kMaxRobotBoxes), refused before anything is
  // recorded when one is invalid.
  Status record(vk::FrameRecorder& frame, std::span<const BodyBox> body = {});
  // Records: the segment layer unseen, the mask and the seen bits empty (a new kernel's layers
  // hold anything until then).
  Status record_clear(vk::FrameRecorder& frame);
  // Records the downloads of the (opened, once morph_mask ran) mask and of the segment layer.
  Status record_download_mask(vk::FrameRecorder& frame);
  Status record_download_segment(vk::FrameRecorder& frame);

  // After a download: the mask as the device holds it, packed; the segment layer a value a cell.
  std::vector<std::uint32_t> mask_words();
  std::vector<std::uint32_t> segment();

  const GridSpec& grid() const { return grid_; }
  vk::StorageBuffer& mask() { return mask_; }
  vk::StorageBuffer& seen_bits() { return seen_bits_; }

 private:
  SegmentFloorKernel() = default;
  GridSpec grid_{};
  float body_margin_ = 0.03f;
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer boxes_, segment_, mask_, seen_bits_;
  vk::BufferView class_layer_view_;  // the mosaic's class layer, 16 cells a texel
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
