#pragma once
// Host wrapper of shaders/depth_points.comp, the first stage of the depth path: a range image to
// world points, with the scatter-max into a per-frame height grid fused into the same dispatch
// when asked (kernels/scatter_max_heights.h). Same meaning as reference/depth_points.h. Records
// into the caller's FrameRecorder, so a frame's stages go in one submit.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/kernels/body_boxes.h"
#include "stepmap/kernels/device_layer.h"
#include "stepmap/kernels/scatter_max_heights.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/depth_points.h"

namespace stepmap::kernels {

layouts::DepthPointsPush make_depth_points_push(const Pose& T_world_cam, float near, float far,
                                                std::uint32_t pixels, bool offsets,
                                                const PointFilters& filters = {},
                                                std::uint32_t width = 0);
// The pipeline variant of depth_points.comp a frame needs: one bit per stage that its push
// constants switch on (offset mask, flying pixels, steep surfaces, body boxes, the fused
// scatter-max and its atomic path), the rest compiled out. Each is made the first time a frame
// asks for it.
enum DepthPointsStage : std::uint32_t {
  kStageOffsets = 1,
  kStageFlying = 2,
  kStageSteep = 4,
  kStageBody = 8,
  kStageScatter = 16,
  kStageNativeFloat = 32,  // the fused scatter's native float atomicMax
};
inline constexpr std::uint32_t kDepthPointsVariants = 64;
// Pixels each invocation of depth_points.comp takes along a row: 8 where the width allows, else
// 4, 2 or 1. The neighbours' fetches are shared along the row, and the fused scatter combines
// the row's points that fall in one cell, so fewer atomics reach the grid (docs/PERFORMANCE.md,
// depth_path).
std::uint32_t pixels_per_invocation(std::uint32_t image_width);
std::uint32_t depth_points_variant(const layouts::DepthPointsPush& push,
                                   ScatterPath path = ScatterPath::OrderedUint);
// Sets the fused scatter's grid in the push constants.
void set_scatter_grid(layouts::DepthPointsPush& push, const GridSpec& grid);

class ScatterMaxKernel;

class DepthPointsKernel {
 public:
  // For one sensor: its ray table (core/depth_rays.h) fixes the image size.
  static Result<DepthPointsKernel> create(const vk::Context& ctx,
                                          std::span<const std::array<float, 4>> rays,
                                          std::uint32_t image_width);

  // Records the range upload (and the offset mask's, when given) and the dispatch. A frame of the
  // wrong size, an offset mask of the wrong shape, a bad pose or interval is refused before
  // anything is recorded.
  // `filters` (core/depth_rays.h) drop flying pixels and points on steep surfaces; `body` (up to
  // kMaxBodyBoxes boxes) drops the points on the robot's own body, grown by filters.body_margin.
  // With `scatter_into` (a scatter kernel made on this kernel's points) the same dispatch also
  // scatters the points into its frame grid, cleared first: what its record() would give, bit
  // for bit, without a second pass over the points. A kernel fuses with one frame grid only (its
  // fused pipelines keep that grid's buffers bound), so the scatter kernel must live as long as
  // frames are recorded with it.
  Status record(vk::FrameRecorder& frame, std::span<const float> depth,
                std::span<const float> offsets, const Pose& T_world_cam, float near, float far,
                const PointFilters& filters = {}, std::span<const BodyBox> body = {},
                ScatterMaxKernel* scatter_into = nullptr);

  vk::StorageBuffer& points() { return points_; }  // pixels x vec4, on the device
  std::uint32_t pixels() const { return pixels_; }

 private:
  DepthPointsKernel() = default;
  std::uint32_t pixels_ = 0;
  std::uint32_t width_ = 0;
  bool rays_uploaded_ = false;
  std::vector<std::array<float, 4>> ray_table_;
  // The pipeline variant a frame needs is made then (a few tens of ms on lavapipe, once), so the
  // context, which outlives every kernel made from it, is kept.
  Result<std::uint32_t> variant_for(const layouts::DepthPointsPush& push,
                                    const ScatterMaxKernel* scatter_into);
  const vk::Context* ctx_ = nullptr;
  std::array<vk::ComputePipeline, kDepthPointsVariants> pipelines_;
  std::array<VkDescriptorSet, kDepthPointsVariants> sets_{};                 // null: not made yet
  VkBuffer fused_heights_ = VK_NULL_HANDLE, fused_counts_ = VK_NULL_HANDLE;  // the fused grid
  vk::StorageBuffer depth_, rays_, offsets_, points_, boxes_;
  vk::BufferView depth_view_, rays_view_, offsets_view_;  // how the shader reads the inputs
};

}  // namespace stepmap::kernels
