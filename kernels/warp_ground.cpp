#include "stepmap/kernels/warp_ground.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "stepmap/core/frame_checks.h"
#include "stepmap/kernels/body_boxes.h"
#include "stepmap/runtime/context.h"
#include "stepmap/shaders/warp_ground.spv.h"

namespace stepmap::kernels {

WarpGroundConfig choose_warp_ground_config(const vk::DeviceSnapshot& device) {
  // 64 invocations = a 32 x 8 cell tile, for 2D locality of the image reads; on llvmpipe a
  // workgroup runs on one thread, 8 lanes at a time (docs/PERFORMANCE.md has the sweep).
  WarpGroundConfig c{8, 8, std::nullopt};
  c.workgroup_x = std::min(c.workgroup_x, device.max_workgroup_size[0]);
  c.workgroup_y = std::min(c.workgroup_y, device.max_workgroup_size[1]);
  while (c.workgroup_x * c.workgroup_y > device.max_workgroup_invocations && c.workgroup_y > 1) {
    c.workgroup_y /= 2;
  }
  return c;
}

WarpImageLayout choose_warp_image_layout(std::uint32_t image_w, std::uint32_t image_h,
                                         const GridSpec& grid) {
  // Where many cells sample each pixel the aligned pixel words pay for the host's expansion and
  // the third more bytes up; where the image has more pixels than the grid has cells they do not
  // (docs/PERFORMANCE.md, camera_path).
  return grid.cell_count() > std::uint64_t{image_w} * image_h ? WarpImageLayout::kRgbx8
                                                              : WarpImageLayout::kRgb8;
}

Status validate(const WarpGroundConfig& c, const vk::DeviceSnapshot& d) {
  if (c.workgroup_x == 0 || c.workgroup_y == 0) {
    return make_error("warp config: workgroup sizes must be positive");
  }
  if (c.workgroup_x > d.max_workgroup_size[0] || c.workgroup_y > d.max_workgroup_size[1] ||
      c.workgroup_x * c.workgroup_y > d.max_workgroup_invocations) {
    return make_error("warp config: workgroup " + std::to_string(c.workgroup_x) + "x" +
                      std::to_string(c.workgroup_y) + " exceeds the device's limits");
  }
  return ok_status();
}

layouts::WarpGroundPush make_warp_ground_push(const CameraModel& camera, const Pose& T_world_cam,
                                              const GridSpec& grid, std::uint32_t pitch,
                                              std::uint32_t frame_index) {
  const Pose T_cam_world = T_world_cam.inverse();
  const Eigen::Matrix3d R = T_cam_world.linear();
  const Eigen::Vector3d t = T_cam_world.translation();
  // Cell (i, j) has centre X = x0 + (i + 1/2) res, Y = y0 + (j + 1/2) res, Z = 0, so its camera
  // coordinates are  r1 X + r2 Y + t  =  (r1 res) i + (r2 res) j + (r1 Xc0 + r2 Yc0 + t).
  const double xc0 = grid.x0 + 0.5 * grid.resolution;
  const double yc0 = grid.y0 + 0.5 * grid.resolution;
  Eigen::Matrix3d m;
  m.col(0) = R.col(0) * grid.resolution;
  m.col(1) = R.col(1) * grid.resolution;
  m.col(2) = R.col(0) * xc0 + R.col(1) * yc0 + t;

  // Infinity would survive as a float, but a finite bound keeps fast-math shader compilers honest.
  const double fold = std::min(fold_radius_sq(camera.distortion), 1e30);
  const auto f = [](double v) {
    return static_cast<float>(v);
  };
  const Distortion& d = camera.distortion;
  layouts::WarpGroundPush push{};
  push.cell_to_cam_row0 = {f(m(0, 0)), f(m(0, 1)), f(m(0, 2)), f(fold)};
  push.cell_to_cam_row1 = {f(m(1, 0)), f(m(1, 1)), f(m(1, 2)), 0.0f};
  push.cell_to_cam_row2 = {f(m(2, 0)), f(m(2, 1)), f(m(2, 2)), 0.0f};
  push.intrinsics = {f(camera.fx), f(camera.fy), f(camera.cx), f(camera.cy)};
  push.distortion_a = {f(d.k1), f(d.k2), f(d.p1), f(d.p2)};
  push.distortion_b = {f(d.k3), f(d.k4), f(d.k5), f(d.k6)};
  push.grid_size = {grid.width, grid.height, 0u, pitch};
  push.frame = {frame_index, camera.width, camera.height, 0u};
  return push;
}

vk::PipelineDesc warp_ground_pipeline_desc(const WarpGroundConfig& config, bool rational_distortion,
                                           bool classify) {
  vk::PipelineDesc desc;
  desc.name = "warp_ground";
  desc.spirv = std::span<const std::uint32_t>(warp_ground_spv);
  desc.bindings.assign(STEPMAP_WARP_GROUND_BINDINGS, vk::BindingKind::StorageBuffer);
  for (const std::uint32_t texel :
       {STEPMAP_WARP_GROUND_BINDING_IMAGE, STEPMAP_WARP_GROUND_BINDING_CLASS_Y_TABLE,
        STEPMAP_WARP_GROUND_BINDING_CLASS_UV_TABLE})
    desc.bindings[texel] = vk::BindingKind::UniformTexelBuffer;
  desc.push_constant_bytes = sizeof(layouts::WarpGroundPush);
  auto& c = desc.specialization;
  c.assign(STEPMAP_WARP_GROUND_CONSTANTS, 0u);
  c[STEPMAP_WARP_GROUND_CONST_GROUP_X] = config.workgroup_x;
  c[STEPMAP_WARP_GROUND_CONST_GROUP_Y] = config.workgroup_y;
  c[STEPMAP_WARP_GROUND_CONST_RATIONAL] = rational_distortion ? 1u : 0u;
  c[STEPMAP_WARP_GROUND_CONST_CLASSIFY] = classify ? 1u : 0u;
  c[STEPMAP_WARP_GROUND_CONST_RGBX] =
      static_cast<std::uint32_t>(config.image_layout.value_or(WarpImageLayout::kRgb8));
  desc.max_descriptor_sets = 1;
  return desc;
}

Result<WarpGroundKernel> WarpGroundKernel::create(const vk::Context& ctx, const CameraModel& camera,
                                                  DeviceFloorMosaic& mosaic,
                                                  std::optional<WarpGroundConfig> config) {
  STEPMAP_TRY(validate(camera));
  WarpGroundKernel k;
  k.camera_ = camera;
  k.grid_ = mosaic.grid();
  k.pitch_ = mosaic.pitch();
  k.config_ = config.value_or(choose_warp_ground_config(ctx.snapshot()));
  STEPMAP_TRY(validate(k.config_, ctx.snapshot()));
  if (!k.config_.image_layout) {
    k.config_.image_layout = choose_warp_image_layout(camera.width, camera.height, k.grid_);
  }

  // RGB8: the bytes rounded up to whole words, plus two words so the shader's three-word read at
  // the last pixel stays inside the buffer. RGBX8: a word a pixel.
  const std::size_t pixels = std::size_t{camera.width} * camera.height;
  const std::size_t words =
      *k.config_.image_layout == WarpImageLayout::kRgbx8 ? pixels : (pixels * 3 + 3) / 4 + 2;
  if (words > ctx.snapshot().max_texel_buffer_elements) {
    return make_error("a " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                      " image needs " + std::to_string(words) +
                      " texel-buffer elements; the device allows " +
                      std::to_string(ctx.snapshot().max_texel_buffer_elements));
  }

  const Distortion& d = camera.distortion;
  const bool rational = d.k4 != 0.0 || d.k5 != 0.0 || d.k6 != 0.0;
  auto pipeline = vk::ComputePipeline::create(
      ctx, warp_ground_pipeline_desc(k.config_, rational, mosaic.classified()));
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(pipeline.value());

  auto image = vk::StorageBuffer::create(ctx, words * 4, vk::HostAccess::Write,
                                         VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!image) return image.error();
  k.image_ = std::move(image.value());
  auto view = vk::BufferView::create(ctx, k.image_.handle(), VK_FORMAT_R32_UINT, words * 4);
  if (!view) return view.error();
  k.image_words_ = std::move(view.value());

  auto occluders = vk::StorageBuffer::create(
      ctx, 2 * sizeof(layouts::vec4) + kMaxOccluders * sizeof(layouts::BodyBoxGpu),
      vk::HostAccess::Write);
  if (!occluders) return occluders.error();
  k.occluders_ = std::move(*occluders);

  auto y_view = vk::BufferView::create(ctx, mosaic.class_y_table().handle(), VK_FORMAT_R8_UINT,
                                       STEPMAP_CLASS_Y_TABLE_BYTES);
  if (!y_view) return y_view.error();
  k.class_y_view_ = std::move(*y_view);
  auto uv_view = vk::BufferView::create(ctx, mosaic.class_uv_table().handle(), VK_FORMAT_R8_UINT,
                                        STEPMAP_CLASS_UV_TABLE_BYTES);
  if (!uv_view) return uv_view.error();
  k.class_uv_view_ = std::move(*uv_view);

  std::array<vk::BindingResource, STEPMAP_WARP_GROUND_BINDINGS> resources{};
  resources[STEPMAP_WARP_GROUND_BINDING_IMAGE] = {VK_NULL_HANDLE, k.image_words_.handle()};
  resources[STEPMAP_WARP_GROUND_BINDING_MOSAIC] = {mosaic.rgba().handle(), VK_NULL_HANDLE};
  resources[STEPMAP_WARP_GROUND_BINDING_LAST_SEEN] = {mosaic.last_seen().handle(), VK_NULL_HANDLE};
  resources[STEPMAP_WARP_GROUND_BINDING_OCCLUDERS] = {k.occluders_.handle(), VK_NULL_HANDLE};
  resources[STEPMAP_WARP_GROUND_BINDING_CLASS_Y_TABLE] = {VK_NULL_HANDLE, k.class_y_view_.handle()};
  resources[STEPMAP_WARP_GROUND_BINDING_CLASS_LAYER] = {mosaic.class_layer().handle(),
                                                        VK_NULL_HANDLE};
  resources[STEPMAP_WARP_GROUND_BINDING_CLASS_UV_TABLE] = {VK_NULL_HANDLE,
                                                           k.class_uv_view_.handle()};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status WarpGroundKernel::record(vk::FrameRecorder& frame, const ImageRGB8View& image,
                                const Pose& T_world_cam, std::uint32_t frame_index,
                                std::span<const BodyBox> occluders, float margin) {
  STEPMAP_TRY(check_floor_camera_frame(camera_, image, T_world_cam, grid_));
  if (occluders.size() > kMaxOccluders) {
    return make_error("warp: " + std::to_string(occluders.size()) + " robot boxes (at most " +
                      std::to_string(kMaxOccluders) + ")");
  }
  if (!(margin >= 0 && std::isfinite(margin))) {
    return make_error("warp: the robot boxes' margin must be finite and >= 0");
  }
  for (const BodyBox& b : occluders) {
    STEPMAP_TRY(validate_pose(b.T_world_box, "warp: a robot box"));
    if (!(b.size.allFinite() && b.size.minCoeff() >= 0)) {
      return make_error("warp: a robot box with a negative or non-finite size");
    }
  }
  // The occluders' header and boxes: uploaded whenever there are boxes; without them the buffer
  // is cleared on the device once (a count of 0.0), so frames without a robot move no extra bytes.
  if (occluders.empty() && !occluders_cleared_) {
    STEPMAP_TRY(frame.fill(occluders_, 0u));
    occluders_cleared_ = true;
    frame.on_discard([this] { occluders_cleared_ = false; });
  } else if (!occluders.empty()) {
    const Eigen::Vector3d c = T_world_cam.translation();
    std::vector<layouts::vec4> words = {
        {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
         static_cast<float>(occluders.size())},
        {static_cast<float>(grid_.x0), static_cast<float>(grid_.y0),
         static_cast<float>(grid_.resolution), 0.0f}};
    for (const layouts::BodyBoxGpu& b : pack_body_boxes(occluders, margin)) {
      words.insert(words.end(), {b.box_row0, b.box_row1, b.box_row2, b.half_size});
    }
    STEPMAP_TRY(frame.upload(occluders_, std::as_bytes(std::span(words))));
    occluders_cleared_ = false;
  }
  const layouts::WarpGroundPush push =
      make_warp_ground_push(camera_, T_world_cam, grid_, pitch_, frame_index);
  if (*config_.image_layout == WarpImageLayout::kRgbx8) {
    STEPMAP_TRY(frame.upload_with(
        image_, image.pixels.size() / 3 * 4,
        [&](std::span<std::byte> host) { expand_rgb8_to_rgbx8(image.pixels, host); }));
  } else {
    STEPMAP_TRY(frame.upload(image_, std::as_bytes(image.pixels)));
  }
  constexpr std::uint32_t kCells = layouts::kWarpGroundCellsPerInvocation;
  const std::uint32_t columns = (grid_.width + kCells - 1) / kCells;
  const std::uint32_t groups_x = (columns + config_.workgroup_x - 1) / config_.workgroup_x;
  const std::uint32_t groups_y = (grid_.height + config_.workgroup_y - 1) / config_.workgroup_y;
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)), groups_x, groups_y);
}

}  // namespace stepmap::kernels
