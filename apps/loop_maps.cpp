#include "apps/loop_maps.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "core/depth_rays.h"
#include "kernels/camera_path.h"
#include "kernels/depth_points.h"
#include "kernels/device_floor_mosaic.h"
#include "kernels/height_map.h"
#include "kernels/warp_ground.h"
#include "reference/camera_path.h"
#include "reference/depth_points.h"
#include "reference/height_map_ops.h"
#include "reference/warp_ground.h"
#include "runtime/context.h"
#include "runtime/frame.h"

namespace stepmap::apps {

namespace {

PointFilters point_filters(const LoopMapSettings& s) {
  PointFilters f;
  f.steep_cos = static_cast<float>(std::cos(s.steep_degrees * std::numbers::pi / 180.0));
  f.body_margin = s.body_margin;
  f.flying_jump = s.flying_jump;
  return f;
}

// Both paths on the device, one submit per frame.
class VulkanLoopMaps final : public LoopMaps {
 public:
  static Result<std::unique_ptr<LoopMaps>> create(const LoopMapSettings& s) {
    vk::ContextOptions context_options;
    context_options.device_selector = s.device;
    context_options.validation = s.validate ? vk::Validation::Required : vk::Validation::Off;
    auto ctx = vk::Context::create(context_options);
    if (!ctx) return ctx.error();
    std::unique_ptr<VulkanLoopMaps> m(new VulkanLoopMaps(s, std::move(*ctx)));
    STEPMAP_TRY(m->build());
    return std::unique_ptr<LoopMaps>(std::move(m));
  }

  Status update(const LoopFrame& f) override {
    Status s = rec_->begin();
    if (s)
      s = warp_->record(*rec_, *f.image, f.T_world_camera, f.index, f.body, settings_.body_margin);
    if (s) s = segmentation_->record(*rec_);
    if (s)
      s = points_->record(*rec_, f.depth->metres, settings_.depth_offsets, f.T_world_depth,
                          settings_.depth_near, settings_.depth_far, filters_, f.body,
                          &*scatter_);  // the scatter-max fused into the same dispatch
    if (s) s = merge_->record(*rec_, f.index, false);
    // The planner reads the median-filtered map; the merged map stays unfiltered for the next
    // frames.
    if (s) s = median_->record(*rec_, settings_.median_radius, settings_.median_min_known);
    if (s) s = segmentation_->record_download(*rec_);
    if (s) s = median_->record_download(*rec_);
    if (s && f.want_mosaic) s = mosaic_->record_download(*rec_);
    if (!s) {
      (void)rec_->submit_and_wait();
      return s;
    }
    auto stats = rec_->submit_and_wait();
    if (!stats) return stats.error();
    bytes_up_ += stats->bytes_host_to_device;
    bytes_down_ += stats->bytes_device_to_host;
    occupancy_ = segmentation_->occupancy();
    heights_ = median_->read_filtered();
    if (f.want_mosaic) mosaic_read_ = mosaic_->read();
    mosaic_fresh_ = f.want_mosaic;
    return ok_status();
  }
  const OccupancyGrid& occupancy() const override { return occupancy_; }
  const HeightMap& heights() const override { return heights_; }
  Result<FloorMosaic> mosaic() override {
    if (mosaic_fresh_ && mosaic_read_) return *mosaic_read_;  // came back with the frame
    Status s = rec_->begin();
    if (s) s = mosaic_->record_download(*rec_);
    if (!s) return s.error();
    auto stats = rec_->submit_and_wait();
    if (!stats) return stats.error();
    mosaic_read_ = mosaic_->read();
    mosaic_fresh_ = true;
    return *mosaic_read_;
  }
  std::string label() const override { return "vulkan on " + ctx_.device_label(); }
  std::uint64_t bytes_up() const override { return bytes_up_; }
  std::uint64_t bytes_down() const override { return bytes_down_; }
  std::uint64_t validation_errors() const override { return ctx_.validation_errors(); }

 private:
  VulkanLoopMaps(const LoopMapSettings& s, vk::Context ctx)
      : settings_(s), ctx_(std::move(ctx)), filters_(point_filters(s)) {}

  Status build() {
    const GridSpec& g = settings_.grid;
    auto mosaic = kernels::DeviceFloorMosaic::create(ctx_, g, settings_.classes);
    if (!mosaic) return mosaic.error();
    mosaic_.emplace(std::move(*mosaic));
    auto warp = kernels::WarpGroundKernel::create(ctx_, settings_.camera, *mosaic_);
    if (!warp) return warp.error();
    warp_.emplace(std::move(*warp));
    kernels::SegmentationOptions seg;
    seg.body_margin = settings_.body_margin;
    auto segmentation = kernels::SegmentationKernels::create(ctx_, *mosaic_, g, seg);
    if (!segmentation) return segmentation.error();
    segmentation_.emplace(std::move(*segmentation));
    const auto rays = depth_ray_table(settings_.depth_camera,
                                      settings_.radial ? DepthKind::kRadial : DepthKind::kZ);
    auto points = kernels::DepthPointsKernel::create(ctx_, rays, settings_.depth_camera.width);
    if (!points) return points.error();
    points_.emplace(std::move(*points));
    auto scatter = kernels::ScatterMaxKernel::create(ctx_, g, points_->points(), points_->pixels());
    if (!scatter) return scatter.error();
    scatter_.emplace(std::move(*scatter));
    auto map = kernels::DeviceHeightMap::create(ctx_, g);
    if (!map) return map.error();
    height_map_.emplace(std::move(*map));
    auto merge = kernels::MergeHeightsKernel::create(ctx_, *scatter_, *height_map_);
    if (!merge) return merge.error();
    merge_.emplace(std::move(*merge));
    auto median = kernels::MedianHeightsKernel::create(ctx_, *height_map_);
    if (!median) return median.error();
    median_.emplace(std::move(*median));
    auto rec = vk::FrameRecorder::create(ctx_, 64);
    if (!rec) return rec.error();
    rec_.emplace(std::move(*rec));
    Status s = rec_->begin();
    if (s) s = mosaic_->record_clear(*rec_);
    if (s) s = height_map_->record_clear(*rec_);
    if (!s) return s;
    auto stats = rec_->submit_and_wait();
    if (!stats) return stats.error();
    occupancy_ = OccupancyGrid::filled(g, kOccUnknown);
    heights_ = HeightMap::filled(g, std::numeric_limits<float>::quiet_NaN());
    return ok_status();
  }

  LoopMapSettings settings_;
  vk::Context ctx_;
  PointFilters filters_;
  std::optional<kernels::DeviceFloorMosaic> mosaic_;
  std::optional<kernels::WarpGroundKernel> warp_;
  std::optional<kernels::SegmentationKernels> segmentation_;
  std::optional<kernels::DepthPointsKernel> points_;
  std::optional<kernels::ScatterMaxKernel> scatter_;
  std::optional<kernels::DeviceHeightMap> height_map_;
  std::optional<kernels::MergeHeightsKernel> merge_;
  std::optional<kernels::MedianHeightsKernel> median_;
  std::optional<vk::FrameRecorder> rec_;
  OccupancyGrid occupancy_;
  HeightMap heights_;
  std::optional<FloorMosaic> mosaic_read_;
  bool mosaic_fresh_ = false;  // mosaic_read_ is the last frame's
  std::uint64_t bytes_up_ = 0, bytes_down_ = 0;
};

// The same stages through the scalar oracles, on the host.
class ReferenceLoopMaps final : public LoopMaps {
 public:
  explicit ReferenceLoopMaps(const LoopMapSettings& s)
      : settings_(s),
        filters_(point_filters(s)),
        rays_(depth_ray_table(s.depth_camera, s.radial ? DepthKind::kRadial : DepthKind::kZ)),
        mosaic_(FloorMosaic::blank(s.grid)),
        occupancy_(OccupancyGrid::filled(s.grid, kOccUnknown)),
        heights_(HeightMap::filled(s.grid, std::numeric_limits<float>::quiet_NaN())) {
    const std::size_t n = s.grid.cell_count();
    layers_.height.assign(n, std::numeric_limits<float>::quiet_NaN());
    layers_.count.assign(n, 0);
    layers_.last_seen.assign(n, kernels::kHeightNeverSeen);
  }

  Status update(const LoopFrame& f) override {
    const GridSpec& g = settings_.grid;
    // The reference warp refuses a bad frame without touching the mosaic, and nothing after it
    // can fail: the maps stay as they were on an error.
    STEPMAP_TRY(reference::warp_ground(*f.image, settings_.camera, f.T_world_camera, f.index,
                                       mosaic_, f.body, settings_.body_margin));
    const auto segment = reference::segment_floor(mosaic_.rgba, mosaic_.last_seen, g.width, g,
                                                  settings_.classes, f.body, settings_.body_margin);
    const auto mask = reference::open_obstacles(segment, g.width, g.height, 3, 3);
    const auto values = reference::occupancy_from_mask(mask, segment, g, g);
    std::vector<reference::Point4> points;
    reference::depth_points(f.depth->metres, rays_, settings_.depth_offsets, f.T_world_depth,
                            settings_.depth_near, settings_.depth_far, points, filters_,
                            settings_.depth_camera.width, f.body);
    std::vector<std::uint32_t> frame_heights, frame_counts;
    reference::scatter_max_heights(points, g, frame_heights, frame_counts);
    reference::merge_heights(frame_heights, frame_counts, f.index, false, layers_);
    std::vector<float> filtered;
    reference::median_heights(layers_.height, g, settings_.median_radius,
                              settings_.median_min_known, filtered);
    for (std::size_t i = 0; i < values.size(); ++i)
      occupancy_.cells[i] =
          values[i] == 100 ? kOccOccupied : (values[i] == 0 ? kOccFree : kOccUnknown);
    heights_.height = std::move(filtered);
    return ok_status();
  }
  const OccupancyGrid& occupancy() const override { return occupancy_; }
  const HeightMap& heights() const override { return heights_; }
  Result<FloorMosaic> mosaic() override { return mosaic_; }
  std::string label() const override { return "reference (scalar, CPU)"; }

 private:
  LoopMapSettings settings_;
  PointFilters filters_;
  std::vector<std::array<float, 4>> rays_;
  FloorMosaic mosaic_;
  reference::HeightLayers layers_;
  OccupancyGrid occupancy_;
  HeightMap heights_;
};

}  // namespace

Result<std::unique_ptr<LoopMaps>> create_loop_maps(const std::string& backend,
                                                   const LoopMapSettings& settings) {
  if (backend == "vulkan") return VulkanLoopMaps::create(settings);
  if (backend == "reference") return std::unique_ptr<LoopMaps>(new ReferenceLoopMaps(settings));
  return make_error("unknown backend '" + backend + "' (vulkan or reference)");
}

}  // namespace stepmap::apps
