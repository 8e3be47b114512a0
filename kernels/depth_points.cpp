#include "stepmap/kernels/depth_points.h"

#include <cmath>
#include <cstring>

#include "stepmap/runtime/context.h"
#include "stepmap/shaders/depth_points.spv.h"
#include "stepmap/shaders/depth_points_native_float.spv.h"

namespace stepmap::kernels {

layouts::DepthPointsPush make_depth_points_push(const Pose& T_world_cam, float near, float far,
                                                std::uint32_t pixels, bool offsets,
                                                const PointFilters& filters, std::uint32_t width) {
  const Eigen::Matrix4d m = T_world_cam.matrix();
  const auto row = [&](int r) {
    return layouts::vec4{static_cast<float>(m(r, 0)), static_cast<float>(m(r, 1)),
                         static_cast<float>(m(r, 2)), static_cast<float>(m(r, 3))};
  };
  layouts::DepthPointsPush push{};
  push.world_row0 = row(0);
  push.world_row1 = row(1);
  push.world_row2 = row(2);
  push.limits = {near, far, filters.flying_jump, filters.steep_cos};
  push.size = {pixels, offsets ? 1u : 0u, width, 0u};
  return push;
}

std::uint32_t pixels_per_invocation(std::uint32_t image_width) {
  for (const std::uint32_t n : {8u, 4u, 2u}) {
    if (image_width % n == 0) return n;
  }
  return 1;
}

std::uint32_t depth_points_variant(const layouts::DepthPointsPush& push, ScatterPath path) {
  std::uint32_t v = 0;
  if (push.size.y != 0) v |= kStageOffsets;
  if (push.limits.z > 0) v |= kStageFlying;
  if (push.limits.w > 0) v |= kStageSteep;
  if (push.size.w != 0) v |= kStageBody;
  if (push.grid_size.z != 0) {
    v |= kStageScatter;
    if (path == ScatterPath::NativeFloat) v |= kStageNativeFloat;
  }
  return v;
}

void set_scatter_grid(layouts::DepthPointsPush& push, const GridSpec& grid) {
  const layouts::ScatterMaxPush s = make_scatter_max_push(grid, 0);
  push.grid = s.grid;
  push.grid_size = {grid.width, grid.height, 1u, 0u};
}

Result<DepthPointsKernel> DepthPointsKernel::create(const vk::Context& ctx,
                                                    std::span<const std::array<float, 4>> rays,
                                                    std::uint32_t image_width) {
  if (image_width == 0 || rays.size() % image_width != 0) {
    return make_error("depth points: a ray table of " + std::to_string(rays.size()) +
                      " pixels is not whole rows of " + std::to_string(image_width));
  }
  if (rays.empty() || rays.size() > (1u << 26)) {
    return make_error("depth points: a ray table of " + std::to_string(rays.size()) +
                      " pixels (1 .. 2^26)");
  }
  DepthPointsKernel k;
  k.pixels_ = static_cast<std::uint32_t>(rays.size());
  k.width_ = image_width;
  k.ray_table_.assign(rays.begin(), rays.end());
  k.ctx_ = &ctx;
  const VkDeviceSize n = k.pixels_;
  if (n > ctx.snapshot().max_texel_buffer_elements) {
    return make_error("depth points: " + std::to_string(n) +
                      " pixels; the device's texel buffers hold " +
                      std::to_string(ctx.snapshot().max_texel_buffer_elements));
  }
  constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  auto depth = vk::StorageBuffer::create(ctx, n * sizeof(float), vk::HostAccess::Write, kTexels);
  auto ray_buffer = vk::StorageBuffer::create(ctx, n * 16, vk::HostAccess::Write, kTexels);
  auto offsets = vk::StorageBuffer::create(ctx, n * sizeof(float), vk::HostAccess::Write, kTexels);
  auto points = vk::StorageBuffer::create(ctx, n * 16, vk::HostAccess::Read, kTexels);
  auto boxes = vk::StorageBuffer::create(ctx, kMaxBodyBoxes * sizeof(layouts::BodyBoxGpu),
                                         vk::HostAccess::Write);
  if (!boxes) return boxes.error();
  if (!depth) return depth.error();
  if (!ray_buffer) return ray_buffer.error();
  if (!offsets) return offsets.error();
  if (!points) return points.error();
  k.depth_ = std::move(*depth);
  k.rays_ = std::move(*ray_buffer);
  k.offsets_ = std::move(*offsets);
  k.points_ = std::move(*points);
  k.boxes_ = std::move(*boxes);
  auto depth_view = vk::BufferView::create(ctx, k.depth_.handle(), VK_FORMAT_R32_SFLOAT, n * 4);
  auto rays_view =
      vk::BufferView::create(ctx, k.rays_.handle(), VK_FORMAT_R32G32B32A32_SFLOAT, n * 16);
  auto offsets_view = vk::BufferView::create(ctx, k.offsets_.handle(), VK_FORMAT_R32_SFLOAT, n * 4);
  if (!depth_view) return depth_view.error();
  if (!rays_view) return rays_view.error();
  if (!offsets_view) return offsets_view.error();
  k.depth_view_ = std::move(*depth_view);
  k.rays_view_ = std::move(*rays_view);
  k.offsets_view_ = std::move(*offsets_view);
  // The plain variant now, so that a device that cannot build the pipeline says so at once.
  STEPMAP_TRY(
      k.variant_for(make_depth_points_push(Pose::Identity(), 0, 1, k.pixels_, false), nullptr));
  return k;
}

Result<std::uint32_t> DepthPointsKernel::variant_for(const layouts::DepthPointsPush& push,
                                                     const ScatterMaxKernel* scatter_into) {
  const std::uint32_t v =
      depth_points_variant(push, scatter_into ? scatter_into->path() : ScatterPath::OrderedUint);
  if (sets_[v] != VK_NULL_HANDLE) return v;
  // The HEIGHTS and COUNTS bindings are the fused scatter's frame grid; the points buffer stands
  // in for them in the variants that compile the scatter out (a statically used binding must hold
  // a buffer).
  VkBuffer heights = points_.handle(), counts = points_.handle();
  if (v & kStageScatter) {
    heights = fused_heights_;
    counts = fused_counts_;
  }
  const bool native = (v & kStageNativeFloat) != 0;
  vk::PipelineDesc desc;
  desc.name = native ? "depth_points_native_float" : "depth_points";
  desc.spirv = native ? std::span<const std::uint32_t>(depth_points_native_float_spv)
                      : std::span<const std::uint32_t>(depth_points_spv);
  desc.bindings.assign(STEPMAP_DEPTH_POINTS_BINDINGS, vk::BindingKind::StorageBuffer);
  for (const std::uint32_t texel :
       {STEPMAP_DEPTH_POINTS_BINDING_DEPTH, STEPMAP_DEPTH_POINTS_BINDING_RAYS,
        STEPMAP_DEPTH_POINTS_BINDING_OFFSETS})
    desc.bindings[texel] = vk::BindingKind::UniformTexelBuffer;
  desc.push_constant_bytes = sizeof(layouts::DepthPointsPush);
  auto& c = desc.specialization;
  c.assign(STEPMAP_DEPTH_POINTS_CONSTANTS, 0u);
  c[STEPMAP_DEPTH_POINTS_CONST_WORKGROUP] = kDepthWorkgroup;
  c[STEPMAP_DEPTH_POINTS_CONST_OFFSETS] = (v & kStageOffsets) ? 1u : 0u;
  c[STEPMAP_DEPTH_POINTS_CONST_FLYING] = (v & kStageFlying) ? 1u : 0u;
  c[STEPMAP_DEPTH_POINTS_CONST_STEEP] = (v & kStageSteep) ? 1u : 0u;
  c[STEPMAP_DEPTH_POINTS_CONST_BODY] = (v & kStageBody) ? 1u : 0u;
  c[STEPMAP_DEPTH_POINTS_CONST_ROW] = pixels_per_invocation(width_);
  c[STEPMAP_DEPTH_POINTS_CONST_SCATTER] = (v & kStageScatter) ? 1u : 0u;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(*ctx_, desc);
  if (!pipeline) return pipeline.error();
  std::array<vk::BindingResource, STEPMAP_DEPTH_POINTS_BINDINGS> resources{};
  resources[STEPMAP_DEPTH_POINTS_BINDING_DEPTH] = {VK_NULL_HANDLE, depth_view_.handle()};
  resources[STEPMAP_DEPTH_POINTS_BINDING_RAYS] = {VK_NULL_HANDLE, rays_view_.handle()};
  resources[STEPMAP_DEPTH_POINTS_BINDING_OFFSETS] = {VK_NULL_HANDLE, offsets_view_.handle()};
  resources[STEPMAP_DEPTH_POINTS_BINDING_POINTS] = {points_.handle(), VK_NULL_HANDLE};
  resources[STEPMAP_DEPTH_POINTS_BINDING_BOXES] = {boxes_.handle(), VK_NULL_HANDLE};
  resources[STEPMAP_DEPTH_POINTS_BINDING_HEIGHTS] = {heights, VK_NULL_HANDLE};
  resources[STEPMAP_DEPTH_POINTS_BINDING_COUNTS] = {counts, VK_NULL_HANDLE};
  auto set = pipeline->bind(resources);
  if (!set) return set.error();
  pipelines_[v] = std::move(*pipeline);
  sets_[v] = *set;
  return v;
}

Status DepthPointsKernel::record(vk::FrameRecorder& frame, std::span<const float> depth,
                                 std::span<const float> offsets, const Pose& T_world_cam,
                                 float near, float far, const PointFilters& filters,
                                 std::span<const BodyBox> body, ScatterMaxKernel* scatter_into) {
  if (depth.size() != pixels_) {
    return make_error("depth points: a frame of " + std::to_string(depth.size()) +
                      " pixels for a sensor of " + std::to_string(pixels_));
  }
  if (!offsets.empty() && offsets.size() != pixels_) {
    return make_error("depth points: an offset mask of " + std::to_string(offsets.size()) +
                      " pixels for a sensor of " + std::to_string(pixels_));
  }
  STEPMAP_TRY(validate_pose(T_world_cam, "depth points: T_world_cam"));
  if (!(near >= 0 && far > near && std::isfinite(far))) {
    return make_error("depth points: the interval needs 0 <= near < far < infinity");
  }
  if (!(filters.flying_jump >= 0 && std::isfinite(filters.flying_jump))) {
    return make_error("depth points: the flying-pixel jump must be finite and >= 0");
  }
  if (!(filters.steep_cos >= 0 && filters.steep_cos < 1)) {
    return make_error("depth points: the steep-surface cosine must lie in [0, 1)");
  }
  if (body.size() > kMaxBodyBoxes) {
    return make_error("depth points: " + std::to_string(body.size()) + " body boxes (at most " +
                      std::to_string(kMaxBodyBoxes) + ")");
  }
  if (!body.empty() && !(filters.body_margin >= 0 && std::isfinite(filters.body_margin))) {
    return make_error("depth points: the body margin must be finite and >= 0");
  }
  for (const BodyBox& b : body) {
    STEPMAP_TRY(validate_pose(b.T_world_box, "depth points: a body box"));
    if (!(b.size.allFinite() && b.size.minCoeff() >= 0)) {
      return make_error("depth points: a body box with a negative or non-finite size");
    }
  }
  if (!rays_uploaded_) {
    STEPMAP_TRY(frame.upload(rays_, std::as_bytes(std::span(ray_table_))));
    rays_uploaded_ = true;
    frame.on_discard([this] { rays_uploaded_ = false; });
  }
  STEPMAP_TRY(frame.upload(depth_, std::as_bytes(depth)));
  if (!offsets.empty()) STEPMAP_TRY(frame.upload(offsets_, std::as_bytes(offsets)));
  if (scatter_into) {
    if (scatter_into->max_points() < pixels_) {
      return make_error("depth points: the fused scatter's kernel takes " +
                        std::to_string(scatter_into->max_points()) + " points, the frame has " +
                        std::to_string(pixels_));
    }
    if (fused_heights_ == VK_NULL_HANDLE) {
      fused_heights_ = scatter_into->heights_buffer().handle();
      fused_counts_ = scatter_into->counts_buffer().handle();
    } else if (fused_heights_ != scatter_into->heights_buffer().handle()) {
      return make_error("depth points: this kernel fuses its scatter with another frame grid");
    }
  }
  layouts::DepthPointsPush push =
      make_depth_points_push(T_world_cam, near, far, pixels_, !offsets.empty(), filters, width_);
  if (scatter_into) set_scatter_grid(push, scatter_into->grid());
  if (!body.empty()) {
    const std::vector<layouts::BodyBoxGpu> packed = pack_body_boxes(body, filters.body_margin);
    STEPMAP_TRY(frame.upload(boxes_, std::as_bytes(std::span(packed))));
    push.size.w = static_cast<std::uint32_t>(packed.size());
  }
  auto v = variant_for(push, scatter_into);
  if (!v) return v.error();
  if (scatter_into) STEPMAP_TRY(scatter_into->record_clear(frame));
  const std::uint32_t per_group = kDepthWorkgroup * pixels_per_invocation(width_);
  return frame.dispatch(pipelines_[*v], sets_[*v], std::as_bytes(std::span(&push, 1)),
                        (pixels_ + per_group - 1) / per_group, 1);
}

}  // namespace stepmap::kernels
