#include "stepmap/apps/map_camera.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "stepmap/apps/camera_replay.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/sensor_frames.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

namespace fs = std::filesystem;

int run_map_camera(const MapCameraOptions& o) {
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("--grid: {}", grid.message());
    return kExitUsage;
  }
  if (o.classes.empty()) {
    spdlog::error(
        "map camera: --classes FILE is required (the colour thresholds; write them "
        "with stepmap segment learn)");
    return kExitUsage;
  }
  auto classes = read_colour_classes(o.classes);
  if (!classes) {
    spdlog::error("map camera: {}", classes.message());
    return kExitUsage;
  }
  GridSpec occupancy_grid = *grid;
  if (o.occupancy_resolution > 0) {
    auto g = grid_from_extent(grid->x0, grid->y0, grid->width_m(), grid->height_m(),
                              o.occupancy_resolution);
    if (!g) {
      spdlog::error("--occupancy-res: {}", g.message());
      return kExitUsage;
    }
    occupancy_grid = *g;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("map camera: {}", recording.message());
    return kExitUsage;
  }
  const bool auto_offset = o.time_offset == "auto";
  double time_offset = 0;
  if (!auto_offset) {
    char* end = nullptr;
    time_offset = std::strtod(o.time_offset.c_str(), &end);
    if (o.time_offset.empty() || *end != '\0' || !std::isfinite(time_offset)) {
      spdlog::error("--time-offset: '{}' is neither seconds nor auto", o.time_offset);
      return kExitUsage;
    }
  } else if (!(o.time_offset_range > 0) || !std::isfinite(o.time_offset_range)) {
    spdlog::error("--time-offset-range: must be positive seconds");
    return kExitUsage;
  }
  localize::SensorFramesOptions frames_options;
  frames_options.sensor = o.sensor;
  frames_options.kinds = {"camera"};
  frames_options.offset_s = time_offset;
  if (o.body_mask && !recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) {
      spdlog::error("map camera: {}", model.message());
      return kExitUsage;
    }
    frames_options.robot = std::move(*model);
  }
  auto sensor = localize::sensor_frames(*recording, frames_options);
  if (!sensor) {
    spdlog::error("map camera: {}", sensor.message());
    return kExitUsage;
  }
  std::optional<ClockOffsetRun> offset;
  if (auto_offset) {
    if (!sensor->body_track) {
      spdlog::error("map camera: --time-offset auto needs a camera on a mocap body; '{}' is fixed",
                    sensor->sensor.name);
      return kExitUsage;
    }
    offset.emplace();
    if (int code = estimate_time_offset(o, *sensor, *offset); code != kExitOk) return code;
    frames_options.offset_s = offset->estimate.offset_s;
    sensor = localize::sensor_frames(*recording, frames_options);
    if (!sensor) {
      spdlog::error("map camera: {}", sensor.message());
      return kExitUsage;
    }
  }
  auto folder = OutputFolder::create(o.out);  // moved into place once the maps are written
  if (!folder) {
    spdlog::error("map camera: {}", folder.message());
    return kExitUsage;
  }
  if (sensor->has_robot_body) {
    spdlog::info("feet mask: {} from robot.csv and body '{}', margin {:.3f} m", o.robot,
                 sensor->sensor.body, o.body_margin);
  }

  mapping::MapSettings map_settings;
  map_settings.grid = *grid;
  map_settings.occupancy_grid = occupancy_grid;
  map_settings.classes = *classes;
  map_settings.cameras = {
      mapping::CameraSensor{sensor->calibration.camera, static_cast<float>(o.body_margin)}};
  map_settings.open_x = map_settings.open_y = o.open;
  map_settings.device = o.device;
  if (auto checked = mapping::checked_settings(map_settings); !checked) {
    spdlog::error("map camera: {}", checked.message());
    return kExitUsage;
  }
  // Settings checked, what is left to fail is the device.
  auto maps = mapping::create_map_builder("vulkan", map_settings);
  if (!maps) {
    spdlog::error("map camera: {}", maps.message());
    return kExitEnvironment;
  }
  mapping::MapBuilder& map_builder = **maps;
  ReplayCount count;
  if (int code = replay_camera_frames(*sensor, map_builder, count); code != kExitOk) return code;
  std::uint32_t blobs = 0;
  const mapping::MapOutputs& maps_out = map_builder.outputs();
  if (Status written = write_camera_maps(folder->path().string(), maps_out, *grid, *classes,
                                         offset ? &*offset : nullptr, blobs);
      !written || !(written = folder->commit())) {
    spdlog::error("map camera: {}", written.message());
    return kExitEnvironment;
  }
  std::printf(
      "%zu frames mapped, %zu skipped, %.1f ms per frame on %s; %llu bytes up per frame; %zu of "
      "%zu cells seen, %u blobs\nwrote %s\n",
      count.merged, count.skipped, 1000.0 * count.seconds / static_cast<double>(count.merged),
      map_builder.label().c_str(), static_cast<unsigned long long>(count.bytes_up),
      maps_out.mosaic.seen_cells(), maps_out.mosaic.grid.cell_count(), blobs, o.out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
