#pragma once
// Host wrapper of shaders/occupancy_from_mask.comp: the occupancy grid at its own resolution
// (100 occupied, 0 free, 255 unknown a cell) from the opened obstacle mask and the seen bits on
// the mosaic's grid. On the mosaic's own grid the dilation of morph_mask writes it instead and
// this kernel dispatches nothing. Same meaning as reference/occupancy_from_mask.h.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"

namespace stepmap::kernels {

class OccupancyFromMaskKernel {
 public:
  // `mask` and `seen_bits` on `mosaic_grid` (a SegmentFloorKernel's).
  static Result<OccupancyFromMaskKernel> create(const vk::Context& ctx, const GridSpec& mosaic_grid,
                                                const GridSpec& occupancy_grid,
                                                vk::StorageBuffer& mask,
                                                vk::StorageBuffer& seen_bits);

  // Whether every occupancy cell is the mosaic cell under it, so that the dilation writes the
  // grid (MorphMaskKernel::record with write_occupancy).
  bool written_by_dilation() const { return written_by_dilation_; }
  // Records every cell to unknown (a new kernel's grid holds anything until then).
  Status record_clear(vk::FrameRecorder& frame) { return frame.fill(occupancy_, 0xFFFFFFFFu); }
  // Records the dispatch (none when written_by_dilation); the cell cover goes up with the first.
  Status record(vk::FrameRecorder& frame);
  Status record_download(vk::FrameRecorder& frame) { return frame.download(occupancy_); }

  // After a download.
  std::vector<std::uint32_t> occupancy_values();  // 100, 0 or 255 a cell
  OccupancyGrid occupancy();

  const GridSpec& grid() const { return occupancy_grid_; }
  vk::StorageBuffer& occupancy_buffer() { return occupancy_; }

 private:
  OccupancyFromMaskKernel() = default;
  GridSpec mosaic_grid_{}, occupancy_grid_{};
  bool written_by_dilation_ = false;
  std::uint32_t pitch_ = 0;  // bytes a row of the occupancy buffer (a byte a cell)
  bool cover_uploaded_ = false;
  std::vector<std::int32_t> cover_words_;
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer cover_, occupancy_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
