#pragma once
// The device-resident global height map (height, count and last-seen layers) and the host
// wrappers of shaders/merge_heights.comp and shaders/median_heights.comp. Same meaning as
// reference/height_map_ops.h. The map stays on the device; only what the planner needs (the
// filtered heights) comes back.
#include <cstdint>
#include <vector>

#include "base/result.h"
#include "core/grid_spec.h"
#include "core/height_map.h"
#include "kernels/depth_points.h"
#include "runtime/buffer.h"
#include "runtime/frame.h"
#include "runtime/pipeline.h"
#include "shaders/layouts/height_map.h"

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

class MergeHeightsKernel {
 public:
  // Merges `frame_grid` (same GridSpec) into `map`.
  static Result<MergeHeightsKernel> create(const vk::Context& ctx, ScatterMaxKernel& frame_grid,
                                           DeviceHeightMap& map);
  Status record(vk::FrameRecorder& frame, std::uint32_t frame_index, bool cumulative_max);

 private:
  MergeHeightsKernel() = default;
  std::uint32_t cells_ = 0;
  bool native_float_ = false;  // the frame grid holds floats, not the ordered-uint encoding
  vk::ComputePipeline pipeline_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

class MedianHeightsKernel {
 public:
  static Result<MedianHeightsKernel> create(const vk::Context& ctx, DeviceHeightMap& map);
  // radius 1 (3x3) or 2 (5x5); an unknown cell is filled when >= min_known neighbours are known.
  Status record(vk::FrameRecorder& frame, std::uint32_t radius, std::uint32_t min_known);
  Status record_download(vk::FrameRecorder& frame) { return frame.download(filtered_); }
  HeightMap read_filtered();

 private:
  MedianHeightsKernel() = default;
  GridSpec grid_{};
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer filtered_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
