#include "apps/map_depth.h"

#include "apps/sensor_frames.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>

#include "core/calibration_file.h"
#include "core/depth_image.h"
#include "core/depth_rays.h"
#include "core/height_map.h"
#include "core/point_cloud.h"
#include "core/recording.h"
#include "core/robot_body.h"
#include "core/robot_model.h"
#include "localize/pose_history.h"
#include "localize/rigid_body.h"
#include "mapping/map_builder.h"

namespace stepmap::apps {

namespace {

// What the mapping loop needs, from either source: per frame its range file, where the sensor
// was and the robot's body (apps/sensor_frames.h), or why either is unknown.
struct DepthSource {
  CameraCalibration calibration;
  std::filesystem::path calibration_dir;  // where the offset mask lies
  bool tof = false;
  std::vector<SensorFrame> frames;
};

Result<DepthSource> from_recording(const MapDepthOptions& o) {
  auto recording = open_recording(o.recording);
  if (!recording) return recording.error();
  SensorFramesOptions options;
  options.sensor = o.sensor;
  options.kinds = {"tof", "depth"};
  options.offset_s = o.offset;
  if (o.body_filter && !recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) return model.error();
    options.robot = std::move(*model);
  }
  auto sensor = sensor_frames(*recording, options);
  if (!sensor) return make_error("map depth: " + sensor.message());
  if (sensor->has_robot_body) {
    spdlog::info("body filter: {} from robot.csv and body '{}', margin {:.3f} m", o.robot,
                 sensor->sensor.body, o.body_margin);
  }
  DepthSource src;
  src.calibration = std::move(sensor->calibration);
  src.calibration_dir = sensor->calibration_dir;
  src.tof = sensor->sensor.kind == "tof";
  src.frames = std::move(sensor->frames);
  return src;
}

// TUM RGB-D layout: DIR/depth.txt (timestamp file), the depth PNGs, and a trajectory of the
// depth camera's optical frame (groundtruth.txt by default), interpolated at each depth stamp.
Result<DepthSource> from_tum(const MapDepthOptions& o) {
  const std::filesystem::path root(o.tum);
  auto list = read_tum_list((root / "depth.txt").string());
  if (!list) return list.error();
  auto poses = read_tum_trajectory(o.poses.empty() ? (root / "groundtruth.txt").string() : o.poses);
  if (!poses) return poses.error();
  if (o.calib.empty())
    return make_error("map depth: TUM data needs --calib (the depth camera's calibration)");
  DepthSource src;
  auto calibration = read_calibration(o.calib);
  if (!calibration) return calibration.error();
  src.calibration = std::move(*calibration);
  src.calibration_dir = std::filesystem::path(o.calib).parent_path();
  src.calibration.depth_scale = o.depth_scale;
  src.tof = false;
  localize::PoseHistoryOptions history_options;
  history_options.capacity = poses->size() + 1;
  history_options.sensor_to_mocap_offset_s = o.offset;
  history_options.max_gap_s = 0.1;
  localize::PoseHistory history(history_options);
  for (const auto& p : *poses) (void)history.push(p.t, p.pose);
  std::uint32_t index = 0;
  for (const StampedFile& f : *list) {
    SensorFrame in;
    in.index = index++;
    in.stamp = f.t;
    in.file = (root / f.file).string();
    in.T_world_sensor = history.at_sensor_time(f.t);
    src.frames.push_back(std::move(in));
  }
  return src;
}

}  // namespace

int run_map_depth(const MapDepthOptions& o) {
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("--grid: {}", grid.message());
    return 2;
  }
  if (o.recording.empty() == o.tum.empty()) {
    spdlog::error("map depth: give either --recording DIR or --tum DIR");
    return 2;
  }
  auto source = o.tum.empty() ? from_recording(o) : from_tum(o);
  if (!source) {
    spdlog::error("{}", source.message());
    return 2;
  }
  const CameraCalibration* calibration = &source->calibration;
  const bool tof = source->tof;
  if (!tof && !(calibration->depth_scale > 0)) {
    spdlog::error(
        "map depth: the depth camera's calibration has no depth_scale (counts per metre)");
    return 2;
  }

  // The ToF's offset mask, when its calibration has one: applied to every frame, and the ranges
  // kept to the interval it holds for.
  std::vector<float> offsets;
  float near = o.near, far = o.far;
  if (!calibration->offset_mask.empty()) {
    const auto mask_path = source->calibration_dir / calibration->offset_mask;
    auto mask = read_depth_tiff(mask_path.string());
    if (!mask || mask->width != calibration->camera.width ||
        mask->height != calibration->camera.height) {
      spdlog::error("map depth: offset mask {}: {}", mask_path.string(),
                    mask ? "wrong size" : mask.message());
      return 2;
    }
    offsets = std::move(mask->metres);
    for (float& v : offsets) {
      if (!std::isfinite(v)) v = 0.0f;  // pixels the calibration could not measure: uncorrected
    }
    near = std::max(near, static_cast<float>(calibration->offset_valid_near));
    far = std::min(far, static_cast<float>(calibration->offset_valid_far));
    spdlog::info("offset mask {} applied; ranges kept to {:.2f}..{:.2f} m", mask_path.string(),
                 near, far);
  }
  // The flying-pixel filter is the ToF's; Z-depth cameras leave holes at edges instead.
  PointFilters filters;
  filters.body_margin = static_cast<float>(o.body_margin);
  filters.flying_jump =
      o.flying_jump >= 0 ? static_cast<float>(o.flying_jump) : (tof ? 0.03f : 0.0f);
  if (!(o.max_slope_deg > 0 && o.max_slope_deg <= 90)) {
    spdlog::error("map depth: --max-slope must lie in (0, 90] degrees");
    return 2;
  }
  filters.steep_cos = o.max_slope_deg >= 90
                          ? 0.0f
                          : static_cast<float>(std::cos(o.max_slope_deg * std::numbers::pi / 180));
  mapping::MapSettings map_settings;
  map_settings.grid = *grid;
  mapping::RangeSensor range;
  range.camera = calibration->camera;
  range.radial = tof;
  range.offsets = std::move(offsets);
  range.near = near;
  range.far = far;
  range.filters = filters;
  map_settings.ranges = {std::move(range)};
  map_settings.cumulative = o.cumulative;
  if (o.median < 0 || o.median > 2) {
    spdlog::error("map depth: --median must be 0, 1 or 2");
    return 2;
  }
  map_settings.median_radius = static_cast<std::uint32_t>(o.median);
  map_settings.median_min_known = o.median == 1 ? 5u : (o.median == 2 ? 13u : 0u);
  map_settings.device = o.device;
  auto maps = mapping::create_map_builder("vulkan", map_settings);
  if (!maps) {
    spdlog::error("map depth: {}", maps.message());
    return 1;
  }
  mapping::MapBuilder& map_builder = **maps;
  // The output folder first, so an unwritable one fails before any work.
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    spdlog::error("map depth: cannot create {}: {}", o.out, ec.message());
    return 2;
  }
  std::optional<PlyWriter> ply;
  if (o.ply != "-") {
    const std::string path =
        o.ply.empty() ? (std::filesystem::path(o.out) / "points.ply").string() : o.ply;
    auto writer = PlyWriter::open(path);
    if (!writer) {
      spdlog::error("{}", writer.message());
      return 2;
    }
    ply = std::move(*writer);
  }
  std::size_t merged = 0, skipped = 0;
  std::uint64_t bytes_up = 0;
  const auto start = std::chrono::steady_clock::now();
  for (const SensorFrame& frame : source->frames) {
    const std::string& file = frame.file;
    auto depth = tof ? read_depth_tiff(file) : read_depth_png16(file, calibration->depth_scale);
    if (!depth) {
      spdlog::warn("frame {}: {}; skipped", frame.index, depth.message());
      ++skipped;
      continue;
    }
    if (!frame.T_world_sensor) {
      spdlog::warn("frame {}: {}; skipped", frame.index, frame.T_world_sensor.message());
      ++skipped;
      continue;
    }
    if (!frame.body) {
      spdlog::warn("frame {}: {}; skipped", frame.index, frame.body.message());
      ++skipped;
      continue;
    }
    const mapping::RangeInput input{0, depth->metres, *frame.T_world_sensor};
    mapping::MapFrame map_frame;
    map_frame.index = frame.index;
    map_frame.body = *frame.body;
    map_frame.ranges = {&input, 1};
    mapping::MapRequest want;
    want.points = ply.has_value();
    if (Status s = map_builder.update(map_frame, want); !s) {
      if (map_builder.device_lost()) {
        spdlog::error("frame {}: {}", frame.index, s.message());
        return 1;
      }
      spdlog::warn("frame {}: {}; skipped", frame.index, s.message());
      ++skipped;
      continue;
    }
    bytes_up = map_builder.last_frame().bytes_host_to_device;
    ++merged;
    if (ply) {
      if (auto written = ply->append(map_builder.outputs().points[0]); !written) {
        spdlog::error("{}", written.message());
        return 1;
      }
    }
  }
  // The median (or the raw map) comes back once, at the end: the map stays on the device.
  mapping::MapRequest want;
  want.heights = true;
  if (Status s = map_builder.fetch(want); !s) {
    spdlog::error("map depth: the map could not be read back: {}", s.message());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const HeightMap& heights = map_builder.outputs().heights;
  std::size_t known = 0;
  for (float h : heights.height) known += std::isfinite(h) ? 1 : 0;
  if (ply) {
    if (auto closed = ply->close(); !closed) {
      spdlog::error("{}", closed.message());
      return 1;
    }
  }
  const std::string yaml = (std::filesystem::path(o.out) / "height.yaml").string();
  if (auto ok = write_height_map(yaml, heights); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  (void)write_height_png((std::filesystem::path(o.out) / "height.png").string(), heights, -0.05f,
                         0.6f);
  std::printf(
      "%zu frames merged, %zu skipped, %.1f ms per frame on %s; %llu bytes up per frame; %zu of "
      "%zu cells known\n"
      "wrote %s%s\n",
      merged, skipped, merged ? 1000.0 * seconds / merged : 0.0, map_builder.label().c_str(),
      static_cast<unsigned long long>(bytes_up), known, heights.height.size(), yaml.c_str(),
      ply ? (" and " + std::to_string(ply->count()) + " points as PLY").c_str() : "");
  return merged > 0 ? 0 : 1;
}

}  // namespace stepmap::apps
