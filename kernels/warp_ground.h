#pragma once
// Host wrapper of shaders/warp_ground.comp: the fused undistort + ground-plane warp of a raw RGB8
// camera frame into the device-resident floor mosaic. Same meaning as reference/warp_ground.h.
#include <cstdint>
#include <optional>
#include <span>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/warp_ground.h"

namespace stepmap::kernels {

// How the raw image sits on the device:
//  - kRgb8: the camera's 3 bytes a pixel as they come (the fewest bytes up); a bilinear row pair
//    is three word fetches at any alignment, then funnel shifts;
//  - kRgbx8: 4 bytes a pixel, expanded on the host as it is copied up (a third more bytes); a row
//    pair is two aligned word fetches. Faster where many cells sample each pixel.
enum class WarpImageLayout : std::uint32_t { kRgb8 = 0, kRgbx8 = 1 };

// The layout for a camera image of image_w x image_h pixels warped into `grid` (a pure function):
// kRgbx8 when the grid has more cells than the image has pixels, kRgb8 otherwise. See the .cpp
// for the measurements behind it.
WarpImageLayout choose_warp_image_layout(std::uint32_t image_w, std::uint32_t image_h,
                                         const GridSpec& grid);

// How the dispatch covers the grid: a workgroup of workgroup_x * workgroup_y invocations, each
// writing layouts::kWarpGroundCellsPerInvocation consecutive cells of a row; and the image's
// layout (unset: choose_warp_image_layout).
struct WarpGroundConfig {
  std::uint32_t workgroup_x = 16;
  std::uint32_t workgroup_y = 4;
  std::optional<WarpImageLayout> image_layout;
};

// Chosen from the device snapshot (a pure function, tested without a GPU): see the .cpp for the
// measurements behind each choice. The image layout is left to the kernel's camera and grid.
WarpGroundConfig choose_warp_ground_config(const vk::DeviceSnapshot& device);

// Checks a configuration against the device's workgroup limits.
Status validate(const WarpGroundConfig& config, const vk::DeviceSnapshot& device);

// The push constants for one frame: the cell -> camera map of T_cam_world = T_world_cam^-1 on
// `grid`, intrinsics, distortion and fold radius, sizes, the layers' row pitch and frame index.
layouts::WarpGroundPush make_warp_ground_push(const CameraModel& camera, const Pose& T_world_cam,
                                              const GridSpec& grid, std::uint32_t pitch,
                                              std::uint32_t frame_index);

// The warp pipeline: its SPIR-V, bindings (image texels, colour layer, last-seen layer,
// occluders, class Y table, class layer, class UV table), push constants and specialization
// constants (workgroup shape, rational distortion or not, whether it writes the class layer, the
// image layout: kRgb8 where the config leaves it unset).
vk::PipelineDesc warp_ground_pipeline_desc(const WarpGroundConfig& config, bool rational_distortion,
                                           bool classify = false);

class WarpGroundKernel {
 public:
  // Binds the kernel to one camera (its image size) and one device mosaic. A mosaic with colour
  // classes gets its class layer written too.
  static Result<WarpGroundKernel> create(const vk::Context& ctx, const CameraModel& camera,
                                         DeviceFloorMosaic& mosaic,
                                         std::optional<WarpGroundConfig> config = std::nullopt);

  // Records the image upload and the warp dispatch. A bad frame (wrong size, invalid pose, camera
  // below the floor) is refused before anything is recorded: the mosaic stays as it was.
  // `occluders` (up to kMaxOccluders): the robot's own boxes this frame, grown by `margin`; cells
  // seen through them keep what the mosaic held.
  Status record(vk::FrameRecorder& frame, const ImageRGB8View& image, const Pose& T_world_cam,
                std::uint32_t frame_index, std::span<const BodyBox> occluders = {},
                float margin = 0.03f);
  static constexpr std::uint32_t kMaxOccluders = 32;

  // The configuration in use, its image layout always set.
  const WarpGroundConfig& config() const { return config_; }

 private:
  WarpGroundKernel() = default;
  CameraModel camera_{};
  GridSpec grid_{};
  std::uint32_t pitch_ = 0;
  WarpGroundConfig config_{};
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer image_;         // the image in config_.image_layout
  vk::BufferView image_words_;      // the same bytes as R32_UINT texels, how the shader reads them
  vk::StorageBuffer occluders_;     // header (camera, count; grid) + the robot's boxes
  bool occluders_cleared_ = false;  // the buffer holds a count of 0
  vk::BufferView class_y_view_, class_uv_view_;  // the mosaic's class tables as R8_UINT texels
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
