#include "kernels/device_floor_mosaic.h"

#include <cstring>

namespace stepmap::kernels {

Result<DeviceFloorMosaic> DeviceFloorMosaic::create(const vk::Context& ctx, const GridSpec& grid) {
  STEPMAP_TRY(validate(grid));
  const VkDeviceSize bytes = grid.cell_count() * sizeof(std::uint32_t);
  auto rgba = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!rgba) return rgba.error();
  auto seen = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!seen) return seen.error();
  return DeviceFloorMosaic(grid, std::move(rgba.value()), std::move(seen.value()));
}

Status DeviceFloorMosaic::record_clear(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.fill(rgba_, 0u));
  return frame.fill(last_seen_, kNeverSeen);
}

Status DeviceFloorMosaic::record_download(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.download(rgba_));
  return frame.download(last_seen_);
}

FloorMosaic DeviceFloorMosaic::read() {
  FloorMosaic m = FloorMosaic::blank(grid_);
  const std::size_t bytes = grid_.cell_count() * sizeof(std::uint32_t);
  std::memcpy(m.rgba.data(), rgba_.host_bytes().data(), bytes);
  std::memcpy(m.last_seen.data(), last_seen_.host_bytes().data(), bytes);
  return m;
}

}  // namespace stepmap::kernels
