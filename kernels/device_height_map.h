#pragma once
// The device-resident global height map: its height, count and last-seen layers
// (kernels/device_layer.h), written by shaders/merge_heights.comp and read by
// shaders/median_heights.comp. The map stays on the device; a download brings its layers back.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/kernels/device_layer.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"

namespace stepmap::kernels {

class DeviceHeightMap {
 public:
  static Result<DeviceHeightMap> create(const vk::Context& ctx, const GridSpec& grid);
  // Unknown heights (NaN), zero counts, never seen.
  Status record_clear(vk::FrameRecorder& frame);
  Status record_download(vk::FrameRecorder& frame);
  // After a download: the layers as plain data.
  HeightMap read_heights();
  std::vector<std::uint32_t> read_counts();
  std::vector<std::uint32_t> read_last_seen();

  const GridSpec& grid() const { return grid_; }
  vk::StorageBuffer& heights() { return heights_; }
  vk::StorageBuffer& counts() { return counts_; }
  vk::StorageBuffer& last_seen() { return last_seen_; }

 private:
  DeviceHeightMap() = default;
  GridSpec grid_{};
  vk::StorageBuffer heights_, counts_, last_seen_;
};

}  // namespace stepmap::kernels
