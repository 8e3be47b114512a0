#include "stepmap/kernels/device_height_map.h"

namespace stepmap::kernels {

namespace {
constexpr std::uint32_t kQuietNaNBits = 0x7FC00000u;
}  // namespace

Result<DeviceHeightMap> DeviceHeightMap::create(const vk::Context& ctx, const GridSpec& grid) {
  STEPMAP_TRY(validate(grid));
  DeviceHeightMap m;
  m.grid_ = grid;
  const VkDeviceSize bytes = layer_bytes(grid);
  auto h = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  auto c = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  auto s = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!h) return h.error();
  if (!c) return c.error();
  if (!s) return s.error();
  m.heights_ = std::move(*h);
  m.counts_ = std::move(*c);
  m.last_seen_ = std::move(*s);
  return m;
}

Status DeviceHeightMap::record_clear(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.fill(heights_, kQuietNaNBits));
  STEPMAP_TRY(frame.fill(counts_, 0u));
  return frame.fill(last_seen_, kNeverSeen);
}

Status DeviceHeightMap::record_download(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.download(heights_));
  STEPMAP_TRY(frame.download(counts_));
  return frame.download(last_seen_);
}

HeightMap DeviceHeightMap::read_heights() {
  return read_float_layer(grid_, heights_);
}
std::vector<std::uint32_t> DeviceHeightMap::read_counts() {
  return counts_.read_words(grid_.cell_count());
}
std::vector<std::uint32_t> DeviceHeightMap::read_last_seen() {
  return last_seen_.read_words(grid_.cell_count());
}

}  // namespace stepmap::kernels
