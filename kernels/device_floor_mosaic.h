#pragma once
// The floor mosaic resident on the device: the colour and last-seen layers live in storage
// buffers across frames; only a download (for files or the planner) brings them back. A mosaic
// made with colour classes also holds a class layer, which the warp writes with the colours
// (shaders/warp_ground.comp) and the segmentation reads (shaders/segment_floor.comp).
#include <array>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/shaders/layouts/camera_path.h"

namespace stepmap::kernels {

// Device layers are stored with rows padded to a multiple of 4 cells, so kernels can move four
// cells with one 16-byte access; padding cells are never read back.
inline std::uint32_t mosaic_row_pitch(std::uint32_t width) {
  return (width + 3u) & ~3u;
}

// The class layer's row in 32-bit words (shaders/layouts/camera_path.h).
inline std::uint32_t class_layer_row_words(std::uint32_t width) {
  return STEPMAP_CLASS_LAYER_ROW_WORDS(width);
}

// A layer of a byte a cell, `row_bytes` a row, as a value a cell in `grid`'s order; all zero if
// `bytes` is shorter than the layer.
std::vector<std::uint32_t> bytes_per_cell(std::span<const std::byte> bytes, std::size_t row_bytes,
                                          const GridSpec& grid);

// The class tables of shaders/layouts/camera_path.h for up to kMaxColourClasses classes.
struct ClassTables {
  std::vector<std::uint8_t> y, uv;  // STEPMAP_CLASS_Y_TABLE_BYTES, STEPMAP_CLASS_UV_TABLE_BYTES
};
ClassTables make_class_tables(std::span<const ColourClass> classes);

class DeviceFloorMosaic {
 public:
  // `classes` (up to kMaxColourClasses, or none): the colour classes the warp classifies with.
  static Result<DeviceFloorMosaic> create(const vk::Context& ctx, const GridSpec& grid,
                                          std::span<const ColourClass> classes = {});

  const GridSpec& grid() const { return grid_; }
  std::uint32_t pitch() const { return mosaic_row_pitch(grid_.width); }
  vk::StorageBuffer& rgba() { return rgba_; }
  vk::StorageBuffer& last_seen() { return last_seen_; }

  // The colour classes, and what the warp keeps for them: the class layer (values as
  // STEPMAP_SEGMENT_*: unseen, floor, or 2 + the first class that holds the colour) and the
  // class tables it looks colours up in (uploaded by record_clear or record_class_table).
  bool classified() const { return classified_; }
  vk::StorageBuffer& class_layer() { return class_layer_; }
  vk::StorageBuffer& class_y_table() { return class_y_table_; }
  vk::StorageBuffer& class_uv_table() { return class_uv_table_; }

  // Records: every cell to "never seen" (colour 0, last_seen = kNeverSeen, class unseen), and
  // the class tables' upload. A new mosaic's layers hold anything until it is cleared.
  Status record_clear(vk::FrameRecorder& frame);
  // Records the class tables' upload alone (for a mosaic whose layers are written otherwise).
  Status record_class_table(vk::FrameRecorder& frame);
  // Records: both layers back to the host; read them with `read` after submit_and_wait.
  Status record_download(vk::FrameRecorder& frame);
  FloorMosaic read();
  // Records the class layer's download; `read_classes` gives it a value a cell afterwards.
  Status record_download_classes(vk::FrameRecorder& frame);
  std::vector<std::uint32_t> read_classes();

 private:
  DeviceFloorMosaic() = default;
  GridSpec grid_{};
  vk::StorageBuffer rgba_;
  vk::StorageBuffer last_seen_;
  bool classified_ = false;
  vk::StorageBuffer class_layer_, class_y_table_, class_uv_table_;
  ClassTables class_tables_;
};

}  // namespace stepmap::kernels
