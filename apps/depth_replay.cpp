#include "stepmap/apps/depth_replay.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/replay_frame.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"

namespace stepmap::apps {

namespace {

Result<DepthSource> from_recording(const MapDepthOptions& o) {
  auto recording = open_recording(o.recording);
  if (!recording) return recording.error();
  localize::SensorFramesOptions options;
  options.sensor = o.sensor;
  options.kinds = {"tof", "depth"};
  options.offset_s = o.offset;
  if (o.body_filter && !recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) return model.error();
    options.robot = std::move(*model);
  }
  auto sensor = localize::sensor_frames(*recording, options);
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
    localize::SensorFrame in;
    in.index = index++;
    in.stamp = f.t;
    in.file = (root / f.file).string();
    in.T_world_sensor = history.at_sensor_time(f.t);
    src.frames.push_back(std::move(in));
  }
  return src;
}

}  // namespace

Result<DepthSource> depth_source(const MapDepthOptions& o) {
  return o.tum.empty() ? from_recording(o) : from_tum(o);
}

int depth_range_sensor(const MapDepthOptions& o, const DepthSource& source,
                       mapping::RangeSensor& range) {
  // The ToF's offset mask, when its calibration has one: applied to every frame, and the ranges
  // kept to the interval it holds for.
  std::vector<float> offsets;
  float near = o.near, far = o.far;
  if (!source.calibration.offset_mask.empty()) {
    const auto mask_path = source.calibration_dir / source.calibration.offset_mask;
    auto mask = read_depth_tiff(mask_path.string());
    if (!mask || mask->width != source.calibration.camera.width ||
        mask->height != source.calibration.camera.height) {
      spdlog::error("map depth: offset mask {}: {}", mask_path.string(),
                    mask ? "wrong size" : mask.message());
      return kExitUsage;
    }
    offsets = std::move(mask->metres);
    for (float& v : offsets) {
      if (!std::isfinite(v)) v = 0.0f;  // pixels the calibration could not measure: uncorrected
    }
    near = std::max(near, static_cast<float>(source.calibration.offset_valid_near));
    far = std::min(far, static_cast<float>(source.calibration.offset_valid_far));
    spdlog::info("offset mask {} applied; ranges kept to {:.2f}..{:.2f} m", mask_path.string(),
                 near, far);
  }
  // The flying-pixel filter is the ToF's; Z-depth cameras leave holes at edges instead.
  PointFilters filters;
  filters.body_margin = static_cast<float>(o.body_margin);
  filters.flying_jump =
      o.flying_jump >= 0 ? static_cast<float>(o.flying_jump) : (source.tof ? 0.03f : 0.0f);
  if (!(o.max_slope_deg > 0 && o.max_slope_deg <= 90)) {
    spdlog::error("map depth: --max-slope must lie in (0, 90] degrees");
    return kExitUsage;
  }
  filters.steep_cos = o.max_slope_deg >= 90
                          ? 0.0f
                          : static_cast<float>(std::cos(o.max_slope_deg * std::numbers::pi / 180));
  range.camera = source.calibration.camera;
  range.radial = source.tof;
  range.offsets = std::move(offsets);
  range.near = near;
  range.far = far;
  range.filters = filters;
  return kExitOk;
}

int replay_depth_frames(const DepthSource& source, mapping::MapBuilder& map_builder, PlyWriter* ply,
                        ReplayCount& count) {
  const auto start = std::chrono::steady_clock::now();
  for (const localize::SensorFrame& frame : source.frames) {
    const std::string& file = frame.file;
    auto depth =
        source.tof ? read_depth_tiff(file) : read_depth_png16(file, source.calibration.depth_scale);
    if (!depth) {
      spdlog::warn("frame {}: {}; skipped", frame.index, depth.message());
      ++count.skipped;
      continue;
    }
    if (!frame.T_world_sensor) {
      spdlog::warn("frame {}: {}; skipped", frame.index, frame.T_world_sensor.message());
      ++count.skipped;
      continue;
    }
    if (!frame.body) {
      spdlog::warn("frame {}: {}; skipped", frame.index, frame.body.message());
      ++count.skipped;
      continue;
    }
    const mapping::RangeInput input{0, depth->metres, *frame.T_world_sensor};
    mapping::MapFrame map_frame;
    map_frame.index = frame.index;
    map_frame.body = *frame.body;
    map_frame.ranges = {&input, 1};
    mapping::MapRequest want;
    want.points = ply != nullptr;
    const FrameFate fate = map_or_skip(map_builder, map_frame, want, count);
    if (fate == FrameFate::Lost) return kExitEnvironment;
    if (fate == FrameFate::Mapped && ply) {
      if (auto written = ply->append(map_builder.outputs().points[0]); !written) {
        spdlog::error("{}", written.message());
        return kExitEnvironment;
      }
    }
  }
  // The median (or the raw map) comes back once, at the end: the map stays on the device.
  mapping::MapRequest want;
  want.heights = true;
  if (Status s = map_builder.fetch(want); !s) {
    spdlog::error("map depth: the map could not be read back: {}", s.message());
    return kExitEnvironment;
  }
  count.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return kExitOk;
}

}  // namespace stepmap::apps
