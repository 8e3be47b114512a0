#pragma once
// Host wrapper of shaders/morph_mask.comp: the opening (erode, then dilate) of the packed obstacle
// mask (kernels/mask_layer.h) with an open_x x open_y rectangle, in place, through a scratch mask
// of its own. The dilation also writes the occupancy grid when that grid is the mosaic's own
// (OccupancyFromMaskKernel::written_by_dilation). Same meaning as reference/morph_mask.h.
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"

namespace stepmap::kernels {

class MorphMaskKernel {
 public:
  // `mask` and `seen_bits` on `grid` (a SegmentFloorKernel's), `occupancy` the buffer the
  // dilation writes when asked (an OccupancyFromMaskKernel's). open_x, open_y: 1 to 63 cells.
  static Result<MorphMaskKernel> create(const vk::Context& ctx, const GridSpec& grid,
                                        vk::StorageBuffer& mask, vk::StorageBuffer& seen_bits,
                                        vk::StorageBuffer& occupancy, std::uint32_t open_x,
                                        std::uint32_t open_y);
  // Records both passes; with `write_occupancy` the dilation writes the occupancy grid too.
  Status record(vk::FrameRecorder& frame, bool write_occupancy);

 private:
  MorphMaskKernel() = default;
  GridSpec grid_{};
  std::uint32_t open_x_ = 3, open_y_ = 3;
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer scratch_;
  VkDescriptorSet sets_[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  // erode, dilate
};

}  // namespace stepmap::kernels
