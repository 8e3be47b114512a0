#include "stepmap/mapping/camera_path.h"

#include "stepmap/kernels/mask_layer.h"
#include "stepmap/reference/morph_mask.h"
#include "stepmap/reference/occupancy_from_mask.h"
#include "stepmap/reference/segment_floor.h"
#include "stepmap/reference/warp_ground.h"

namespace stepmap::mapping {

Result<std::unique_ptr<VulkanCameraPath>> VulkanCameraPath::create(const vk::Context& ctx,
                                                                   const MapSettings& s) {
  std::unique_ptr<VulkanCameraPath> p(new VulkanCameraPath());
  auto mosaic = kernels::DeviceFloorMosaic::create(ctx, s.grid, s.classes);
  if (!mosaic) return mosaic.error();
  p->mosaic_.emplace(std::move(*mosaic));
  p->warps_.reserve(s.cameras.size());
  for (const CameraSensor& camera : s.cameras) {
    auto warp = kernels::WarpGroundKernel::create(ctx, camera.camera, *p->mosaic_);
    if (!warp) return warp.error();
    p->warps_.push_back(std::move(*warp));
    p->margins_.push_back(camera.body_margin);
  }
  auto segment = kernels::SegmentFloorKernel::create(ctx, *p->mosaic_);
  if (!segment) return segment.error();
  p->segment_.emplace(std::move(*segment));
  auto occupancy = kernels::OccupancyFromMaskKernel::create(
      ctx, s.grid, s.occupancy_grid, p->segment_->mask(), p->segment_->seen_bits());
  if (!occupancy) return occupancy.error();
  p->occupancy_.emplace(std::move(*occupancy));
  auto morph =
      kernels::MorphMaskKernel::create(ctx, s.grid, p->segment_->mask(), p->segment_->seen_bits(),
                                       p->occupancy_->occupancy_buffer(), s.open_x, s.open_y);
  if (!morph) return morph.error();
  p->morph_.emplace(std::move(*morph));
  return p;
}

Status VulkanCameraPath::record_clear(vk::FrameRecorder& rec) {
  STEPMAP_TRY(mosaic_->record_clear(rec));
  STEPMAP_TRY(segment_->record_clear(rec));
  return occupancy_->record_clear(rec);
}

Status VulkanCameraPath::record(vk::FrameRecorder& rec, const MapFrame& frame) {
  if (frame.images.empty()) return ok_status();
  for (const CameraInput& in : frame.images) {
    const Status s = warps_[in.sensor].record(rec, in.image, in.T_world_sensor, frame.index,
                                              frame.body, margins_[in.sensor]);
    if (!s) return make_error("camera " + std::to_string(in.sensor) + ": " + s.message());
  }
  // The robot is handled by the warp (what it hides keeps its older colour), so no floor cell
  // takes the robot's colours; the segmentation's footprint mask stays off: it would also clear a
  // real obstacle the robot stands beside or on.
  STEPMAP_TRY(segment_->record(rec));
  STEPMAP_TRY(morph_->record(rec, occupancy_->written_by_dilation()));
  return occupancy_->record(rec);
}

Status VulkanCameraPath::record_download(vk::FrameRecorder& rec, const MapRequest& want) {
  if (want.occupancy || want.obstacles || want.segments) {
    STEPMAP_TRY(segment_->record_download_mask(rec));
    if (want.segments) STEPMAP_TRY(segment_->record_download_segment(rec));
    STEPMAP_TRY(occupancy_->record_download(rec));
  }
  if (want.mosaic) STEPMAP_TRY(mosaic_->record_download(rec));
  return ok_status();
}

void VulkanCameraPath::read(const MapRequest& want, MapOutputs& out) {
  if (want.occupancy) out.occupancy = occupancy_->occupancy();
  if (want.obstacles) out.obstacle_words = segment_->mask_words();
  if (want.segments) out.segments = segment_->segment();
  if (want.mosaic) out.mosaic = mosaic_->read();
}

ReferenceCameraPath::ReferenceCameraPath(const MapSettings& s)
    : settings_(s),
      mosaic_(FloorMosaic::blank(s.grid)),
      segment_(s.grid.cell_count(), reference::kSegmentUnseen),
      mask_(s.grid.cell_count(), 0u),
      values_(s.occupancy_grid.cell_count(), 255u) {}

Status ReferenceCameraPath::apply(const MapFrame& frame) {
  if (frame.images.empty()) return ok_status();
  const GridSpec& g = settings_.grid;
  // The reference warp refuses a bad image without touching the mosaic it is given; with more
  // than one image a copy takes them, so a refusal of the second leaves the first unapplied too.
  FloorMosaic staged;
  FloorMosaic* target = &mosaic_;
  if (frame.images.size() > 1) {
    staged = mosaic_;
    target = &staged;
  }
  for (const CameraInput& in : frame.images) {
    const CameraSensor& sensor = settings_.cameras[in.sensor];
    const Status s = reference::warp_ground(in.image, sensor.camera, in.T_world_sensor, frame.index,
                                            *target, frame.body, sensor.body_margin);
    if (!s) return make_error("camera " + std::to_string(in.sensor) + ": " + s.message());
  }
  if (target == &staged) mosaic_ = std::move(staged);
  segment_ =
      reference::segment_floor(mosaic_.rgba, mosaic_.last_seen, g.width, g, settings_.classes);
  mask_ =
      reference::open_obstacles(segment_, g.width, g.height, settings_.open_x, settings_.open_y);
  values_ = reference::occupancy_from_mask(mask_, segment_, g, settings_.occupancy_grid);
  return ok_status();
}

void ReferenceCameraPath::read(const MapRequest& want, MapOutputs& out) const {
  if (want.occupancy) out.occupancy = occupancy_from_values(settings_.occupancy_grid, values_);
  if (want.obstacles) out.obstacle_words = kernels::pack_mask(mask_, settings_.grid);
  if (want.segments) out.segments = segment_;
  if (want.mosaic) out.mosaic = mosaic_;
}

}  // namespace stepmap::mapping
