#pragma once
// The camera path of a MapBuilder (mapping/map_builder.h), assembled once: each camera's image
// warped onto the floor mosaic, then the mosaic's colour segmentation, the opening of its
// obstacle mask and the occupancy grid. Two implementations with one meaning: VulkanCameraPath
// records the kernels of kernels/ into the caller's frame (its maps stay on the device);
// ReferenceCameraPath runs the scalar oracles of reference/ on the host. Both refuse a bad frame
// before any map changes.
#include <memory>
#include <optional>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/morph_mask.h"
#include "stepmap/kernels/occupancy_from_mask.h"
#include "stepmap/kernels/segment_floor.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/runtime/frame.h"

namespace stepmap::mapping {

class VulkanCameraPath {
 public:
  // `settings` as checked_settings returns them, with at least one camera.
  static Result<std::unique_ptr<VulkanCameraPath>> create(const vk::Context& ctx,
                                                          const MapSettings& settings);
  // Every cell to never seen.
  Status record_clear(vk::FrameRecorder& rec);
  // The frame's warps, then one segmentation of the mosaic (none when the frame has no image).
  Status record(vk::FrameRecorder& rec, const MapFrame& frame);
  Status record_download(vk::FrameRecorder& rec, const MapRequest& want);
  // After the submit: what record_download brought back.
  void read(const MapRequest& want, MapOutputs& out);

 private:
  VulkanCameraPath() = default;
  std::vector<float> margins_;  // per camera
  std::optional<kernels::DeviceFloorMosaic> mosaic_;
  std::vector<kernels::WarpGroundKernel> warps_;  // per camera
  std::optional<kernels::SegmentFloorKernel> segment_;
  std::optional<kernels::OccupancyFromMaskKernel> occupancy_;
  std::optional<kernels::MorphMaskKernel> morph_;
};

class ReferenceCameraPath {
 public:
  explicit ReferenceCameraPath(const MapSettings& settings);
  // Warps every image, or refuses the frame with the mosaic untouched.
  Status apply(const MapFrame& frame);
  void read(const MapRequest& want, MapOutputs& out) const;

 private:
  MapSettings settings_;
  FloorMosaic mosaic_;
  // The segmentation's layers as of the last frame with an image.
  std::vector<std::uint32_t> segment_, mask_, values_;
};

}  // namespace stepmap::mapping
