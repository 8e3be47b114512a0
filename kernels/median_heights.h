#pragma once
// Host wrapper of shaders/median_heights.comp: the unknown-aware median of the global height
// map's heights into a filtered layer of its own (3x3 or 5x5; holes filled when enough neighbours
// are known), which is what the planner reads. Same meaning as reference/median_heights.h.
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/core/height_map.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/height_map.h"

namespace stepmap::kernels {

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
