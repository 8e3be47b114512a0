#pragma once
// Host wrappers of the camera path's kernels after the warp (shaders/segment_floor.comp,
// shaders/morph_mask.comp, shaders/occupancy_from_mask.comp): the device mosaic's class layer
// (written by the warp) to the segment layer, the opening of the obstacle mask, and the occupancy
// grid at its own resolution. Same meaning as reference/segment_floor.h, morph_mask.h and
// occupancy_from_mask.h. All record into the caller's frame, after the warp, so a frame's camera
// path is one submit.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/result.h"
#include "core/colour_classes.h"
#include "core/grid_spec.h"
#include "core/occupancy_grid.h"
#include "core/robot_body.h"
#include "kernels/device_floor_mosaic.h"
#include "runtime/buffer.h"
#include "runtime/frame.h"
#include "runtime/pipeline.h"
#include "shaders/layouts/camera_path.h"

namespace stepmap::kernels {

struct SegmentationOptions {
  std::uint32_t open_x = 3, open_y = 3;  // the opening's rectangle [cells]
  float body_margin = 0.03f;             // around the robot's boxes whose floor is never obstacle
};

class SegmentationKernels {
 public:
  static constexpr std::uint32_t kMaxRobotBoxes = 32;

  // The mosaic must have colour classes (DeviceFloorMosaic::create): the warp classifies each
  // colour it writes, and the segmentation reads those classes.
  static Result<SegmentationKernels> create(const vk::Context& ctx, DeviceFloorMosaic& mosaic,
                                            const GridSpec& occupancy_grid,
                                            const SegmentationOptions& options = {});

  // Records the segmentation (which packs the obstacle mask too), the two passes of the opening
  // and the occupancy grid (written by the dilation when it is the mosaic's own grid). `body`:
  // the robot's boxes this frame (up to kMaxRobotBoxes).
  Status record(vk::FrameRecorder& frame, std::span<const BodyBox> body = {});
  // Records the downloads: the opened mask (packed 32 cells a word: 1/32 of the bytes) and the
  // occupancy grid (what labelling and the planner need), and the segment layer when asked.
  Status record_download(vk::FrameRecorder& frame, bool segment_too = false);

  // After a download. mask(): one word a cell (0 or 1); mask_words(): as the device holds it,
  // packed 32 cells a word, (width + 31) / 32 words a row, for label_packed_runs.
  std::vector<std::uint32_t> mask();
  std::vector<std::uint32_t> mask_words();
  std::vector<std::uint32_t> segment();
  std::vector<std::uint32_t> occupancy_values();  // 100, 0 or 255 per cell
  OccupancyGrid occupancy();

  const GridSpec& grid() const { return grid_; }
  const GridSpec& occupancy_grid() const { return occupancy_grid_; }

 private:
  SegmentationKernels() = default;
  GridSpec grid_{}, occupancy_grid_{};
  SegmentationOptions options_{};
  std::uint32_t words_per_row_ = 0;
  std::uint32_t occupancy_pitch_ = 0;      // bytes a row of the occupancy buffer (a byte a cell)
  bool occupancy_is_mosaic_grid_ = false;  // then the dilation writes it
  vk::ComputePipeline segment_pipeline_, morph_pipeline_, occupancy_pipeline_;
  vk::StorageBuffer boxes_, segment_, mask_a_, mask_b_, seen_bits_, cover_, occupancy_;
  vk::BufferView class_layer_view_;  // the mosaic's class layer, 16 cells a texel
  bool tables_uploaded_ = false;
  std::vector<std::int32_t> cover_words_;
  VkDescriptorSet segment_set_ = VK_NULL_HANDLE, occupancy_set_ = VK_NULL_HANDLE;
  VkDescriptorSet morph_sets_[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  // erode, dilate
};

}  // namespace stepmap::kernels
