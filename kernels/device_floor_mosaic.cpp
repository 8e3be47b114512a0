#include "kernels/device_floor_mosaic.h"

#include <cstring>

namespace stepmap::kernels {

Result<DeviceFloorMosaic> DeviceFloorMosaic::create(const vk::Context& ctx, const GridSpec& grid) {
  STEPMAP_TRY(validate(grid));
  const VkDeviceSize bytes =
      VkDeviceSize{mosaic_row_pitch(grid.width)} * grid.height * sizeof(std::uint32_t);
  // Texel buffers too: the segmentation reads both layers through texel-buffer views (a SIMD
  // gather on llvmpipe, where a storage-buffer load is a loop over the lanes).
  auto rgba = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read,
                                        VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!rgba) return rgba.error();
  auto seen = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read,
                                        VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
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
  const auto* rgba = reinterpret_cast<const std::uint32_t*>(rgba_.host_bytes().data());
  const auto* seen = reinterpret_cast<const std::uint32_t*>(last_seen_.host_bytes().data());
  const std::size_t row_bytes = std::size_t{grid_.width} * sizeof(std::uint32_t);
  for (std::uint32_t j = 0; j < grid_.height; ++j) {
    std::memcpy(&m.rgba[grid_.index(0, j)], rgba + std::size_t{j} * pitch(), row_bytes);
    std::memcpy(&m.last_seen[grid_.index(0, j)], seen + std::size_t{j} * pitch(), row_bytes);
  }
  return m;
}

}  // namespace stepmap::kernels
