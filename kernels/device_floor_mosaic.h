#pragma once
// The floor mosaic resident on the device: the colour and last-seen layers live in storage
// buffers across frames; only a download (for files or the planner) brings them back.
#include "core/floor_mosaic.h"
#include "core/result.h"
#include "runtime/buffer.h"
#include "runtime/frame.h"

namespace stepmap::kernels {

// Device layers are stored with rows padded to a multiple of 4 cells, so kernels can move four
// cells with one 16-byte access; padding cells are never read back.
inline std::uint32_t mosaic_row_pitch(std::uint32_t width) {
  return (width + 3u) & ~3u;
}

class DeviceFloorMosaic {
 public:
  static Result<DeviceFloorMosaic> create(const vk::Context& ctx, const GridSpec& grid);

  const GridSpec& grid() const { return grid_; }
  std::uint32_t pitch() const { return mosaic_row_pitch(grid_.width); }
  vk::StorageBuffer& rgba() { return rgba_; }
  vk::StorageBuffer& last_seen() { return last_seen_; }

  // Records: every cell to "never seen" (colour 0, last_seen = kNeverSeen).
  Status record_clear(vk::FrameRecorder& frame);
  // Records: both layers back to the host; read them with `read` after submit_and_wait.
  Status record_download(vk::FrameRecorder& frame);
  FloorMosaic read();

 private:
  DeviceFloorMosaic(GridSpec g, vk::StorageBuffer rgba, vk::StorageBuffer seen)
      : grid_(g), rgba_(std::move(rgba)), last_seen_(std::move(seen)) {}
  GridSpec grid_;
  vk::StorageBuffer rgba_;
  vk::StorageBuffer last_seen_;
};

}  // namespace stepmap::kernels
