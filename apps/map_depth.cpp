#include "apps/map_depth.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/calibration_file.h"
#include "core/depth_image.h"
#include "core/depth_rays.h"
#include "core/height_map.h"
#include "core/recording.h"
#include "kernels/depth_points.h"
#include "kernels/height_map.h"
#include "localize/pose_history.h"
#include "localize/rigid_body.h"
#include "runtime/context.h"
#include "runtime/frame.h"

namespace stepmap::apps {

int run_map_depth(const MapDepthOptions& o) {
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("--grid: {}", grid.message());
    return 2;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("{}", recording.message());
    return 2;
  }
  const SensorEntry* sensor = nullptr;
  for (const SensorEntry& s : recording->sensors) {
    if ((o.sensor.empty() && (s.kind == "tof" || s.kind == "depth")) || s.name == o.sensor) {
      sensor = &s;
      break;
    }
  }
  if (!sensor || (sensor->kind != "tof" && sensor->kind != "depth")) {
    spdlog::error("map depth: no depth or ToF sensor '{}' in {}/sensors.yaml", o.sensor,
                  o.recording);
    return 2;
  }
  auto calibration = read_calibration((recording->root / sensor->calibration).string());
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return 2;
  }
  const bool tof = sensor->kind == "tof";
  if (!tof && !(calibration->depth_scale > 0)) {
    spdlog::error("map depth: {} has no depth_scale (counts per metre)", sensor->calibration);
    return 2;
  }
  // Where the sensor was: its mocap body's track, or its fixed floor pose.
  const MocapBody* body = sensor->body.empty() ? nullptr : recording->body(sensor->body);
  if (!body && !calibration->T_world_cam) {
    spdlog::error("map depth: sensor '{}' has neither a mocap body nor a floor pose", sensor->name);
    return 2;
  }
  if (body && !body->T_body_sensor) {
    spdlog::error("map depth: body '{}' has no T_body_sensor (run stepmap calibrate extrinsics)",
                  body->name);
    return 2;
  }
  const MocapTrial& trial = recording->mocap.trial;
  localize::PoseHistoryOptions history_options;
  history_options.capacity = trial.frame_count() + 1;
  history_options.sensor_to_mocap_offset_s = o.offset;
  history_options.max_gap_s = 3.5 / trial.rate_hz;
  localize::PoseHistory history(history_options);
  if (body) {
    const auto columns = localize::marker_columns(*body, trial);
    for (std::size_t f = 0; f < trial.frame_count(); ++f) {
      auto fit = localize::fit_body_in_frame(*body, trial, columns, f);
      if (fit) (void)history.push(trial.times[f], fit->T_world_body);
    }
  }

  vk::ContextOptions context_options;
  context_options.device_selector = o.device;
  auto ctx = vk::Context::create(context_options);
  if (!ctx) {
    spdlog::error("{}", ctx.message());
    return 1;
  }
  // The ToF's offset mask, when its calibration has one: applied to every frame, and the ranges
  // kept to the interval it holds for.
  std::vector<float> offsets;
  float near = o.near, far = o.far;
  if (!calibration->offset_mask.empty()) {
    const auto mask_path =
        (recording->root / sensor->calibration).parent_path() / calibration->offset_mask;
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
  const auto rays = depth_ray_table(calibration->camera, tof ? DepthKind::kRadial : DepthKind::kZ);
  auto points = kernels::DepthPointsKernel::create(*ctx, rays, calibration->camera.width);
  if (!points) {
    spdlog::error("{}", points.message());
    return 1;
  }
  auto scatter = kernels::ScatterMaxKernel::create(*ctx, *grid, points->points(), points->pixels());
  auto map = kernels::DeviceHeightMap::create(*ctx, *grid);
  if (!scatter || !map) {
    spdlog::error("map depth: {}", !scatter ? scatter.message() : map.message());
    return 1;
  }
  auto merge = kernels::MergeHeightsKernel::create(*ctx, *scatter, *map);
  auto median = kernels::MedianHeightsKernel::create(*ctx, *map);
  auto rec = vk::FrameRecorder::create(*ctx);
  if (!merge || !median || !rec) {
    spdlog::error("map depth: kernels could not be created");
    return 1;
  }
  if (!rec->begin() || !map->record_clear(*rec) || !rec->submit_and_wait()) {
    spdlog::error("map depth: the map could not be cleared");
    return 1;
  }
  // The flying-pixel filter is the ToF's; Z-depth cameras leave holes at edges instead.
  const float flying =
      o.flying_jump >= 0 ? static_cast<float>(o.flying_jump) : (tof ? 0.03f : 0.0f);
  std::size_t merged = 0, skipped = 0;
  std::uint64_t bytes_up = 0;
  const auto start = std::chrono::steady_clock::now();
  for (const FrameEntry& frame : recording->frames.at(sensor->name)) {
    const std::string file = recording->frame_file(sensor->name, frame).string();
    auto depth = tof ? read_depth_tiff(file) : read_depth_png16(file, calibration->depth_scale);
    if (!depth) {
      spdlog::warn("frame {}: {}; skipped", frame.index, depth.message());
      ++skipped;
      continue;
    }
    Pose T_world_sensor = calibration->T_world_cam ? *calibration->T_world_cam : Pose::Identity();
    if (body) {
      auto pose = history.at_sensor_time(frame.t);
      if (!pose) {
        spdlog::warn("frame {}: {}; skipped", frame.index, pose.message());
        ++skipped;
        continue;
      }
      T_world_sensor = *pose * *body->T_body_sensor;
    }
    Status s = rec->begin();
    if (s) s = points->record(*rec, depth->metres, offsets, T_world_sensor, near, far, flying);
    if (s) s = scatter->record(*rec, points->pixels());
    if (s) s = merge->record(*rec, frame.index, o.cumulative);
    if (!s) {
      spdlog::warn("frame {}: {}; skipped", frame.index, s.message());
      ++skipped;
      (void)rec->submit_and_wait();  // closes the frame's command buffer; nothing was recorded
      continue;
    }
    auto stats = rec->submit_and_wait();
    if (!stats) {
      spdlog::error("frame {}: {}", frame.index, stats.message());
      return 1;
    }
    bytes_up = stats->bytes_host_to_device;
    ++merged;
  }
  // The median (or the raw map) comes back once, at the end: the map stays on the device.
  Status s = rec->begin();
  if (s && o.median > 0)
    s = median->record(*rec, static_cast<std::uint32_t>(o.median), o.median == 1 ? 5u : 13u);
  if (s) s = o.median > 0 ? median->record_download(*rec) : map->record_download(*rec);
  if (s) s = map->record_download(*rec);
  if (!s || !rec->submit_and_wait()) {
    spdlog::error("map depth: the map could not be read back");
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const HeightMap heights = o.median > 0 ? median->read_filtered() : map->read_heights();
  std::size_t known = 0;
  for (float h : heights.height) known += std::isfinite(h) ? 1 : 0;
  std::filesystem::create_directories(o.out);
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
      "wrote %s\n",
      merged, skipped, merged ? 1000.0 * seconds / merged : 0.0, ctx->device_label().c_str(),
      static_cast<unsigned long long>(bytes_up), known, heights.height.size(), yaml.c_str());
  return merged > 0 ? 0 : 1;
}

}  // namespace stepmap::apps
