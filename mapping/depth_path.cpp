#include "stepmap/mapping/depth_path.h"

#include <cstring>
#include <limits>

#include "stepmap/core/depth_rays.h"
#include "stepmap/reference/depth_points.h"
#include "stepmap/reference/scatter_max_heights.h"

namespace stepmap::mapping {

namespace {

std::vector<std::array<float, 4>> rays_of(const RangeSensor& sensor) {
  return depth_ray_table(sensor.camera, sensor.radial ? DepthKind::kRadial : DepthKind::kZ);
}

HeightMap median_of(const MapSettings& s, const std::vector<float>& heights) {
  HeightMap out{s.grid, {}};
  reference::median_heights(heights, s.grid, s.median_radius, s.median_min_known, out.height);
  return out;
}

}  // namespace

Result<std::unique_ptr<VulkanDepthPath>> VulkanDepthPath::create(const vk::Context& ctx,
                                                                 const MapSettings& s) {
  std::unique_ptr<VulkanDepthPath> p(new VulkanDepthPath());
  p->settings_ = s;
  auto map = kernels::DeviceHeightMap::create(ctx, s.grid);
  if (!map) return map.error();
  p->map_.emplace(std::move(*map));
  for (const RangeSensor& range : s.ranges) {
    auto sensor = std::make_unique<Sensor>();
    auto points = kernels::DepthPointsKernel::create(ctx, rays_of(range), range.camera.width);
    if (!points) return points.error();
    sensor->points.emplace(std::move(*points));
    auto scatter = kernels::ScatterMaxKernel::create(ctx, s.grid, sensor->points->points(),
                                                     sensor->points->pixels());
    if (!scatter) return scatter.error();
    sensor->scatter.emplace(std::move(*scatter));
    auto merge = kernels::MergeHeightsKernel::create(ctx, *sensor->scatter, *p->map_);
    if (!merge) return merge.error();
    sensor->merge.emplace(std::move(*merge));
    p->sensors_.push_back(std::move(sensor));
  }
  if (s.median_radius > 0) {
    auto median = kernels::MedianHeightsKernel::create(ctx, *p->map_);
    if (!median) return median.error();
    p->median_.emplace(std::move(*median));
  }
  return p;
}

Status VulkanDepthPath::record_clear(vk::FrameRecorder& rec) {
  return map_->record_clear(rec);
}

Status VulkanDepthPath::record(vk::FrameRecorder& rec, const MapFrame& frame,
                               const MapRequest& want) {
  for (const RangeInput& in : frame.ranges) {
    const RangeSensor& range = settings_.ranges[in.sensor];
    Sensor& sensor = *sensors_[in.sensor];
    // The scatter-max fused into the point kernel's dispatch.
    const Status s =
        sensor.points->record(rec, in.metres, range.offsets, in.T_world_sensor, range.near,
                              range.far, range.filters, frame.body, &*sensor.scatter);
    if (!s) return make_error("range sensor " + std::to_string(in.sensor) + ": " + s.message());
    STEPMAP_TRY(sensor.merge->record(rec, frame.index, settings_.cumulative));
    if (want.points) STEPMAP_TRY(rec.download(sensor.points->points()));
  }
  return ok_status();
}

Status VulkanDepthPath::record_download(vk::FrameRecorder& rec, const MapRequest& want) {
  if (!want.heights) return ok_status();
  if (!median_) return map_->record_download(rec);
  STEPMAP_TRY(median_->record(rec, settings_.median_radius, settings_.median_min_known));
  return median_->record_download(rec);
}

void VulkanDepthPath::read(const MapRequest& want, const MapFrame* frame, MapOutputs& out) {
  if (want.heights) out.heights = median_ ? median_->read_filtered() : map_->read_heights();
  if (want.points && frame) {
    out.points.assign(sensors_.size(), {});
    for (const RangeInput& in : frame->ranges) {
      kernels::DepthPointsKernel& points = *sensors_[in.sensor]->points;
      const auto bytes = points.points().host_bytes();
      auto& list = out.points[in.sensor];
      list.resize(points.pixels());
      std::memcpy(list.data(), bytes.data(), list.size() * sizeof(list[0]));
    }
  }
}

ReferenceDepthPath::ReferenceDepthPath(const MapSettings& s) : settings_(s) {
  for (const RangeSensor& range : s.ranges) rays_.push_back(rays_of(range));
  points_.resize(s.ranges.size());
  const std::size_t n = s.grid.cell_count();
  layers_.height.assign(n, std::numeric_limits<float>::quiet_NaN());
  layers_.count.assign(n, 0);
  layers_.last_seen.assign(n, kNeverSeen);
}

Status ReferenceDepthPath::check(const MapFrame& frame) const {
  for (const RangeInput& in : frame.ranges) {
    if (auto ok = validate_pose(in.T_world_sensor, "depth points: the sensor's pose"); !ok)
      return make_error("range sensor " + std::to_string(in.sensor) + ": " + ok.message());
  }
  return ok_status();
}

void ReferenceDepthPath::apply(const MapFrame& frame) {
  for (const RangeInput& in : frame.ranges) {
    const RangeSensor& range = settings_.ranges[in.sensor];
    auto& points = points_[in.sensor];
    reference::depth_points(in.metres, rays_[in.sensor], range.offsets, in.T_world_sensor,
                            range.near, range.far, points, range.filters, range.camera.width,
                            frame.body);
    reference::scatter_max_heights(points, settings_.grid, frame_heights_, frame_counts_);
    reference::merge_heights(frame_heights_, frame_counts_, frame.index, settings_.cumulative,
                             layers_);
  }
}

void ReferenceDepthPath::read(const MapRequest& want, const MapFrame* frame,
                              MapOutputs& out) const {
  if (want.heights) {
    out.heights = settings_.median_radius > 0 ? median_of(settings_, layers_.height)
                                              : HeightMap{settings_.grid, layers_.height};
  }
  if (want.points && frame) {
    out.points.assign(points_.size(), {});
    for (const RangeInput& in : frame->ranges) out.points[in.sensor] = points_[in.sensor];
  }
}

}  // namespace stepmap::mapping
