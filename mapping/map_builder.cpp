#include "stepmap/mapping/map_builder.h"

#include "stepmap/kernels/body_boxes.h"
#include "stepmap/kernels/mask_layer.h"

#include <cmath>
#include <limits>
#include <string>

namespace stepmap::mapping {

static_assert(kMaxBodyBoxes == kernels::kMaxBodyBoxes, "the API's body limit is the kernels'");

namespace {

std::string camera_name(std::size_t i) {
  return "camera " + std::to_string(i);
}
std::string range_name(std::size_t i) {
  return "range sensor " + std::to_string(i);
}

bool finite_nonnegative(float v) {
  return std::isfinite(v) && v >= 0;
}

Status check_box(const BodyBox& b) {
  STEPMAP_TRY(validate_pose(b.T_world_box, "map frame: a body box"));
  if (!(b.size.allFinite() && b.size.minCoeff() >= 0))
    return make_error("map frame: a body box with a negative or non-finite size");
  return ok_status();
}

}  // namespace

MapBuilder::MapBuilder(MapSettings settings) : settings_(std::move(settings)) {
  out_.occupancy = OccupancyGrid::filled(settings_.occupancy_grid, kOccUnknown);
  out_.heights = HeightMap::filled(settings_.grid, std::numeric_limits<float>::quiet_NaN());
  out_.mosaic = FloorMosaic::blank(settings_.grid);
}

Status MapBuilder::check_shapes(const MapFrame& frame) const {
  if (frame.index == kNeverSeen)
    return make_error("map frame: index 0xFFFFFFFF is reserved (the never-seen stamp)");
  std::vector<bool> seen(settings_.cameras.size(), false);
  for (const CameraInput& in : frame.images) {
    if (in.sensor >= settings_.cameras.size())
      return make_error("map frame: an image of " + camera_name(in.sensor) +
                        ", which is not set up");
    if (seen[in.sensor]) return make_error("map frame: two images of " + camera_name(in.sensor));
    seen[in.sensor] = true;
    const CameraModel& c = settings_.cameras[in.sensor].camera;
    if (in.image.width != c.width || in.image.height != c.height ||
        in.image.pixels.size() != std::size_t{c.width} * c.height * 3) {
      return make_error("image is " + std::to_string(in.image.width) + "x" +
                        std::to_string(in.image.height) + " RGB8, " + camera_name(in.sensor) +
                        "'s calibration " + std::to_string(c.width) + "x" +
                        std::to_string(c.height));
    }
  }
  seen.assign(settings_.ranges.size(), false);
  for (const RangeInput& in : frame.ranges) {
    if (in.sensor >= settings_.ranges.size())
      return make_error("map frame: a range frame of " + range_name(in.sensor) +
                        ", which is not set up");
    if (seen[in.sensor]) return make_error("map frame: two frames of " + range_name(in.sensor));
    seen[in.sensor] = true;
    const CameraModel& c = settings_.ranges[in.sensor].camera;
    if (in.metres.size() != std::size_t{c.width} * c.height) {
      return make_error("map frame: " + range_name(in.sensor) + "'s frame has " +
                        std::to_string(in.metres.size()) + " pixels, its calibration " +
                        std::to_string(c.width) + "x" + std::to_string(c.height));
    }
  }
  if (frame.body.size() > kMaxBodyBoxes) {
    return make_error("map frame: " + std::to_string(frame.body.size()) + " body boxes (at most " +
                      std::to_string(kMaxBodyBoxes) + ")");
  }
  for (const BodyBox& b : frame.body) STEPMAP_TRY(check_box(b));
  return ok_status();
}

std::vector<std::uint32_t> obstacle_cells(std::span<const std::uint32_t> words,
                                          const GridSpec& grid) {
  return kernels::unpack_mask(words, grid);
}

Result<MapSettings> checked_settings(const MapSettings& settings) {
  MapSettings s = settings;
  if (auto ok = validate(s.grid); !ok) return make_error("map settings: grid: " + ok.message());
  if (s.occupancy_grid.width == 0) s.occupancy_grid = s.grid;
  if (auto ok = validate(s.occupancy_grid); !ok)
    return make_error("map settings: occupancy grid: " + ok.message());
  if (s.cameras.empty() && s.ranges.empty())
    return make_error("map settings: no camera and no range sensor");
  if (!s.cameras.empty() && s.classes.empty())
    return make_error("map settings: the cameras' segmentation needs colour classes");
  if (s.classes.size() > kMaxColourClasses) {
    return make_error("map settings: " + std::to_string(s.classes.size()) +
                      " colour classes (at most " + std::to_string(kMaxColourClasses) + ")");
  }
  if (s.open_x == 0 || s.open_y == 0 || s.open_x > 63 || s.open_y > 63)
    return make_error("map settings: the opening's rectangle must be 1 .. 63 cells a side");
  for (std::size_t i = 0; i < s.cameras.size(); ++i) {
    const CameraSensor& c = s.cameras[i];
    if (auto ok = validate(c.camera); !ok)
      return make_error("map settings: " + camera_name(i) + ": " + ok.message());
    if (!finite_nonnegative(c.body_margin))
      return make_error("map settings: " + camera_name(i) + "'s body margin must be finite, >= 0");
  }
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const RangeSensor& r = s.ranges[i];
    const std::string name = range_name(i);
    if (auto ok = validate(r.camera); !ok)
      return make_error("map settings: " + name + ": " + ok.message());
    if (!(finite_nonnegative(r.near) && std::isfinite(r.far) && r.far > r.near))
      return make_error("map settings: " + name + "'s ranges must satisfy 0 <= near < far");
    if (!r.offsets.empty() && r.offsets.size() != std::size_t{r.camera.width} * r.camera.height)
      return make_error("map settings: " + name + "'s offset mask is not its image's size");
    const PointFilters& f = r.filters;
    if (!(finite_nonnegative(f.flying_jump) && finite_nonnegative(f.body_margin)))
      return make_error("map settings: " + name + "'s flying jump and body margin must be >= 0");
    if (!(f.steep_cos >= 0 && f.steep_cos < 1))
      return make_error("map settings: " + name + "'s steep-surface cosine must lie in [0, 1)");
  }
  if (s.median_radius > 2) return make_error("map settings: the median's radius is 0, 1 or 2");
  if (s.median_radius == 0) s.median_min_known = 0;
  const std::uint32_t side = 2 * s.median_radius + 1;
  if (s.median_min_known > side * side) {
    return make_error("map settings: the median fills a cell from at most " +
                      std::to_string(side * side) + " neighbours");
  }
  return s;
}

Result<std::unique_ptr<MapBuilder>> create_map_builder(const std::string& backend,
                                                       const MapSettings& settings) {
  if (backend == "vulkan") return create_owned_vulkan_map_builder(settings);
  if (backend == "reference") return create_reference_map_builder(settings);
  return make_error("unknown backend '" + backend + "' (vulkan or reference)");
}

}  // namespace stepmap::mapping
