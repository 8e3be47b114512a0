#include "stepmap/kernels/device_floor_mosaic.h"

#include <cstring>
#include <string>

namespace stepmap::kernels {

std::vector<std::uint32_t> bytes_per_cell(std::span<const std::byte> bytes, std::size_t row_bytes,
                                          const GridSpec& grid) {
  std::vector<std::uint32_t> v(grid.cell_count(), 0);
  if (bytes.size() < row_bytes * grid.height) return v;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      v[grid.index(i, j)] = std::to_integer<std::uint32_t>(bytes[j * row_bytes + i]);
    }
  }
  return v;
}

ClassTables make_class_tables(std::span<const ColourClass> classes) {
  ClassTables t;
  t.y.assign(STEPMAP_CLASS_Y_TABLE_BYTES, 0);
  t.uv.assign(STEPMAP_CLASS_UV_TABLE_BYTES, 0);
  for (std::size_t i = 0; i < classes.size() && i < kMaxColourClasses; ++i) {
    const ColourClass& c = classes[i];
    const auto bit = static_cast<std::uint8_t>(1u << i);
    for (unsigned y = c.lo[0]; y <= c.hi[0]; ++y) t.y[y] |= bit;
    for (unsigned u = c.lo[1]; u <= c.hi[1]; ++u) {
      for (unsigned v = c.lo[2]; v <= c.hi[2]; ++v) t.uv[256 * u + v] |= bit;
    }
  }
  return t;
}

Result<DeviceFloorMosaic> DeviceFloorMosaic::create(const vk::Context& ctx, const GridSpec& grid,
                                                    std::span<const ColourClass> classes) {
  STEPMAP_TRY(validate(grid));
  if (classes.size() > kMaxColourClasses) {
    return make_error("device mosaic: at most " + std::to_string(kMaxColourClasses) +
                      " colour classes (got " + std::to_string(classes.size()) + ")");
  }
  DeviceFloorMosaic m;
  m.grid_ = grid;
  const VkDeviceSize bytes =
      VkDeviceSize{mosaic_row_pitch(grid.width)} * grid.height * sizeof(std::uint32_t);
  auto rgba = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!rgba) return rgba.error();
  m.rgba_ = std::move(*rgba);
  auto seen = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!seen) return seen.error();
  m.last_seen_ = std::move(*seen);
  // The class layer and tables exist without classes too (the warp binds them whatever), the
  // layer at its smallest then. The segmentation and the warp read them as texel buffers.
  const VkBufferUsageFlags texel = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  m.classified_ = !classes.empty();
  const VkDeviceSize class_bytes =
      m.classified() ? VkDeviceSize{class_layer_row_words(grid.width)} * grid.height * 4 : 16;
  auto layer = vk::StorageBuffer::create(ctx, class_bytes, vk::HostAccess::Read, texel);
  if (!layer) return layer.error();
  m.class_layer_ = std::move(*layer);
  auto y_table =
      vk::StorageBuffer::create(ctx, STEPMAP_CLASS_Y_TABLE_BYTES, vk::HostAccess::Write, texel);
  if (!y_table) return y_table.error();
  m.class_y_table_ = std::move(*y_table);
  auto uv_table =
      vk::StorageBuffer::create(ctx, STEPMAP_CLASS_UV_TABLE_BYTES, vk::HostAccess::Write, texel);
  if (!uv_table) return uv_table.error();
  m.class_uv_table_ = std::move(*uv_table);
  m.class_tables_ = make_class_tables(classes);
  return m;
}

Status DeviceFloorMosaic::record_class_table(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.upload(class_y_table_, std::as_bytes(std::span(class_tables_.y))));
  return frame.upload(class_uv_table_, std::as_bytes(std::span(class_tables_.uv)));
}

Status DeviceFloorMosaic::record_clear(vk::FrameRecorder& frame) {
  STEPMAP_TRY(record_class_table(frame));
  STEPMAP_TRY(frame.fill(rgba_, 0u));
  STEPMAP_TRY(frame.fill(class_layer_, STEPMAP_SEGMENT_UNSEEN));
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

Status DeviceFloorMosaic::record_download_classes(vk::FrameRecorder& frame) {
  if (!classified()) return make_error("device mosaic: no colour classes, so no class layer");
  return frame.download(class_layer_);
}

std::vector<std::uint32_t> DeviceFloorMosaic::read_classes() {
  if (!classified()) return std::vector<std::uint32_t>(grid_.cell_count(), STEPMAP_SEGMENT_UNSEEN);
  return bytes_per_cell(class_layer_.host_bytes(),
                        std::size_t{class_layer_row_words(grid_.width)} * 4, grid_);
}

}  // namespace stepmap::kernels
