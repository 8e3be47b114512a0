#include "stepmap/kernels/scatter_max_heights.h"

#include <cstring>

#include "stepmap/core/depth_rays.h"
#include "stepmap/runtime/context.h"
#include "stepmap/shaders/scatter_max_heights.spv.h"
#include "stepmap/shaders/scatter_max_heights_native_float.spv.h"

namespace stepmap::kernels {

namespace {
constexpr std::uint32_t kOrderedNoPoint = 0;                  // below every encoded height
constexpr std::uint32_t kNegativeInfinityBits = 0xFF800000u;  // the native path's empty cell
}  // namespace

std::string_view to_string(ScatterPath path) {
  return path == ScatterPath::NativeFloat ? "native float atomicMax" : "ordered-uint atomicMax";
}

Result<ScatterPath> choose_scatter_path(const vk::DeviceSnapshot& device, ScatterRequest request) {
  switch (request) {
    case ScatterRequest::Portable:
      return ScatterPath::OrderedUint;
    case ScatterRequest::Native:
      if (!device.float32_atomic_min_max) {
        return make_error(
            "scatter-max: the native float path needs VK_EXT_shader_atomic_float2 "
            "(shaderBufferFloat32AtomicMinMax), which " +
            device.name + " does not have");
      }
      return ScatterPath::NativeFloat;
    case ScatterRequest::Auto:
      break;
  }
  return device.float32_atomic_min_max ? ScatterPath::NativeFloat : ScatterPath::OrderedUint;
}

layouts::ScatterMaxPush make_scatter_max_push(const GridSpec& grid, std::uint32_t points) {
  layouts::ScatterMaxPush push{};
  push.grid = {static_cast<float>(grid.x0), static_cast<float>(grid.y0),
               static_cast<float>(1.0 / grid.resolution), 0.0f};
  push.size = {grid.width, grid.height, points, 0u};
  return push;
}

Result<ScatterMaxKernel> ScatterMaxKernel::create(const vk::Context& ctx, const GridSpec& grid,
                                                  vk::StorageBuffer& points,
                                                  std::uint32_t max_points,
                                                  ScatterRequest request) {
  STEPMAP_TRY(validate(grid));
  auto path = choose_scatter_path(ctx.snapshot(), request);
  if (!path) return path.error();
  if (max_points == 0) return make_error("scatter-max: a kernel for no points");
  if (points.size() < VkDeviceSize{max_points} * 16) {
    return make_error("scatter-max: the points buffer holds fewer than " +
                      std::to_string(max_points) + " points");
  }
  if ((points.usage() & VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT) == 0) {
    return make_error(
        "scatter-max: the points buffer was not made with "
        "VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT");
  }
  if (max_points > ctx.snapshot().max_texel_buffer_elements) {
    return make_error("scatter-max: " + std::to_string(max_points) +
                      " points; the device's texel buffers hold " +
                      std::to_string(ctx.snapshot().max_texel_buffer_elements));
  }
  ScatterMaxKernel k;
  k.grid_ = grid;
  k.path_ = *path;
  k.max_points_ = max_points;
  vk::PipelineDesc desc;
  const bool native = k.path_ == ScatterPath::NativeFloat;
  desc.name = native ? "scatter_max_heights_native_float" : "scatter_max_heights";
  desc.spirv = native ? std::span<const std::uint32_t>(scatter_max_heights_native_float_spv)
                      : std::span<const std::uint32_t>(scatter_max_heights_spv);
  desc.bindings.assign(STEPMAP_SCATTER_MAX_BINDINGS, vk::BindingKind::StorageBuffer);
  desc.bindings[STEPMAP_SCATTER_MAX_BINDING_POINTS] = vk::BindingKind::UniformTexelBuffer;
  desc.push_constant_bytes = sizeof(layouts::ScatterMaxPush);
  desc.specialization.assign(STEPMAP_SCATTER_MAX_CONSTANTS, 0u);
  desc.specialization[STEPMAP_SCATTER_MAX_CONST_WORKGROUP] = kDepthWorkgroup;
  desc.specialization[STEPMAP_SCATTER_MAX_CONST_RUN] = kScatterRun;
  desc.max_descriptor_sets = 1;
  auto pipeline = vk::ComputePipeline::create(ctx, desc);
  if (!pipeline) return pipeline.error();
  k.pipeline_ = std::move(*pipeline);
  const VkDeviceSize bytes = layer_bytes(grid);
  auto heights = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  auto counts = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!heights) return heights.error();
  if (!counts) return counts.error();
  k.heights_ = std::move(*heights);
  k.counts_ = std::move(*counts);
  auto view = vk::BufferView::create(ctx, points.handle(), VK_FORMAT_R32G32B32A32_SFLOAT,
                                     VkDeviceSize{max_points} * 16);
  if (!view) return view.error();
  k.points_view_ = std::move(*view);
  std::array<vk::BindingResource, STEPMAP_SCATTER_MAX_BINDINGS> resources{};
  resources[STEPMAP_SCATTER_MAX_BINDING_POINTS] = {VK_NULL_HANDLE, k.points_view_.handle()};
  resources[STEPMAP_SCATTER_MAX_BINDING_HEIGHTS] = {k.heights_.handle(), VK_NULL_HANDLE};
  resources[STEPMAP_SCATTER_MAX_BINDING_COUNTS] = {k.counts_.handle(), VK_NULL_HANDLE};
  auto set = k.pipeline_.bind(resources);
  if (!set) return set.error();
  k.set_ = *set;
  return k;
}

Status ScatterMaxKernel::record(vk::FrameRecorder& frame, std::uint32_t count) {
  if (count > max_points_) {
    return make_error("scatter-max: " + std::to_string(count) +
                      " points, the kernel was made for " + std::to_string(max_points_));
  }
  STEPMAP_TRY(record_clear(frame));
  const layouts::ScatterMaxPush push = make_scatter_max_push(grid_, count);
  return frame.dispatch(pipeline_, set_, std::as_bytes(std::span(&push, 1)),
                        std::max(1u, (count + kPointsPerScatterGroup - 1) / kPointsPerScatterGroup),
                        1);
}

Status ScatterMaxKernel::record_clear(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.fill(
      heights_, path_ == ScatterPath::NativeFloat ? kNegativeInfinityBits : kOrderedNoPoint));
  return frame.fill(counts_, 0u);
}

Status ScatterMaxKernel::record_download(vk::FrameRecorder& frame) {
  STEPMAP_TRY(frame.download(heights_));
  return frame.download(counts_);
}

std::vector<std::uint32_t> ScatterMaxKernel::heights() {
  std::vector<std::uint32_t> words = heights_.read_words(grid_.cell_count());
  if (path_ == ScatterPath::NativeFloat) {
    const std::span<const std::uint32_t> n = counts();
    for (std::size_t i = 0; i < words.size(); ++i) {
      float h = 0.0f;
      std::memcpy(&h, &words[i], sizeof h);
      words[i] = n[i] == 0 ? kOrderedNoPoint : ordered_height(h);
    }
  }
  return words;
}

std::span<const std::uint32_t> ScatterMaxKernel::counts() {
  const auto bytes = counts_.host_bytes();
  return {reinterpret_cast<const std::uint32_t*>(bytes.data()), grid_.cell_count()};
}

}  // namespace stepmap::kernels
