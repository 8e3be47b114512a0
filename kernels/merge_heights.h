#pragma once
// Host wrapper of shaders/merge_heights.comp: a per-frame height grid (kernels/
// scatter_max_heights.h) into the global height map, observed cells taking the frame's height
// (or the cumulative maximum), their count and the frame's index. Same meaning as
// reference/merge_heights.h. Records into the caller's FrameRecorder.
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/kernels/scatter_max_heights.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/height_map.h"

namespace stepmap::kernels {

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

}  // namespace stepmap::kernels
