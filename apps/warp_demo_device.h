#pragma once
// The warp demo's Vulkan side: a context, the floor mosaic resident on the device, the ground
// warp kernel and one frame recorder. Each frame is one submit. A frame refused while it is being
// recorded is discarded unsubmitted, so none of it runs and the device mosaic stays as the frames
// before left it. Its members refer to its own context: it is set up in place (`open`) and never
// copied or moved.
#include <cstdint>
#include <optional>
#include <string>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"

namespace stepmap::apps {

class WarpDemoDevice {
 public:
  WarpDemoDevice() = default;
  WarpDemoDevice(const WarpDemoDevice&) = delete;
  WarpDemoDevice& operator=(const WarpDemoDevice&) = delete;

  // The context on the device `selector` picks (validation required with `validate`), the mosaic
  // over `grid`, the kernel for `camera`, and the mosaic cleared on the device. Call once; on an
  // error the object is not usable.
  Status open(const std::string& selector, bool validate, const CameraModel& camera,
              const GridSpec& grid);

  std::string device_label() const { return ctx_->device_label(); }

  // Warps `image`, seen from T_world_cam, into the mosaic as frame `frame`; with `download` the
  // same submit also downloads the mosaic for read(). Adds the frame's GPU time and host-to-device
  // bytes to `gpu_ms` and `bytes_up` when it ran.
  Status warp(const ImageRGB8& image, const Pose& T_world_cam, std::uint32_t frame, bool download,
              double& gpu_ms, std::uint64_t& bytes_up);

  // The mosaic as the last downloading frame left it.
  FloorMosaic read() { return device_mosaic_->read(); }

 private:
  std::optional<vk::Context> ctx_;
  std::optional<kernels::DeviceFloorMosaic> device_mosaic_;
  std::optional<kernels::WarpGroundKernel> kernel_;
  std::optional<vk::FrameRecorder> recorder_;
};

}  // namespace stepmap::apps
