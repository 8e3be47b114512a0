#pragma once
// Host wrapper of shaders/scatter_max_heights.comp: world points (vec4s, w = 0 for none) to a
// per-frame height grid, the highest point and the number of points per cell, device-resident.
// Same meaning as reference/scatter_max_heights.h. The same scatter also runs fused into
// shaders/depth_points.comp (kernels/depth_points.h). Records into the caller's FrameRecorder.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/kernels/device_layer.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/depth_points.h"

namespace stepmap::kernels {

// How the height-map scatter-max combines points in a cell (shaders/scatter_max_heights.comp).
enum class ScatterPath {
  OrderedUint,  // portable: atomicMax on an order-preserving uint encoding (any Vulkan device)
  NativeFloat,  // atomicMax on floats (VK_EXT_shader_atomic_float2 shaderBufferFloat32AtomicMinMax)
};
std::string_view to_string(ScatterPath path);

enum class ScatterRequest { Auto, Portable, Native };

// Auto takes the native path where the device has it. Both give the same bits; the native one
// saves the encode and decode. Native on a device without the feature is an error, so a test
// that forces it skips visibly instead of passing on the other path.
Result<ScatterPath> choose_scatter_path(const vk::DeviceSnapshot& device, ScatterRequest request);

// Scatter-max: consecutive points per invocation, combined per cell before the atomics.
inline constexpr std::uint32_t kScatterRun = 4;
inline constexpr std::uint32_t kPointsPerScatterGroup = kDepthWorkgroup * kScatterRun;

layouts::ScatterMaxPush make_scatter_max_push(const GridSpec& grid, std::uint32_t points);

class ScatterMaxKernel {
 public:
  // A per-frame height grid for up to `max_points` points at a time, read from `points` (vec4s,
  // w = 0 for none), which must have been made with VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT
  // (DepthPointsKernel's are). `request` picks the atomic path (choose_scatter_path above); Auto
  // takes the native float one where the device has it.
  static Result<ScatterMaxKernel> create(const vk::Context& ctx, const GridSpec& grid,
                                         vk::StorageBuffer& points, std::uint32_t max_points,
                                         ScatterRequest request = ScatterRequest::Auto);

  // Records the clear of both layers and the scatter of `count` points.
  Status record(vk::FrameRecorder& frame, std::uint32_t count);
  // Records the clear alone (the fused scatter of DepthPointsKernel::record does the rest).
  Status record_clear(vk::FrameRecorder& frame);
  // Records the download of both layers (read them after the submit).
  Status record_download(vk::FrameRecorder& frame);

  // Valid after a download. Heights in the ordered-uint encoding (0 = no point) whichever path
  // ran: the native path's floats are encoded on the host, so both compare with the reference.
  std::vector<std::uint32_t> heights();
  std::span<const std::uint32_t> counts();
  const GridSpec& grid() const { return grid_; }
  std::uint32_t max_points() const { return max_points_; }
  ScatterPath path() const { return path_; }
  vk::StorageBuffer& heights_buffer() { return heights_; }
  vk::StorageBuffer& counts_buffer() { return counts_; }

 private:
  ScatterMaxKernel() = default;
  GridSpec grid_{};
  ScatterPath path_ = ScatterPath::OrderedUint;
  std::uint32_t max_points_ = 0;
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer heights_, counts_;
  vk::BufferView points_view_;  // the points as the shader reads them
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
