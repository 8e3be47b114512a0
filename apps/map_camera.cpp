#include "apps/map_camera.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "apps/sensor_frames.h"
#include "core/blobs.h"
#include "core/colour_classes.h"
#include "core/floor_mosaic.h"
#include "core/height_map.h"
#include "core/image_io.h"
#include "core/occupancy_grid.h"
#include "localize/clock_offset.h"
#include "mapping/map_builder.h"

namespace stepmap::apps {

namespace fs = std::filesystem;

namespace {

// A mask on the grid as a PNG, row 0 = the highest y (as map images).
Status write_grid_mask(const std::string& path, const GridSpec& grid,
                       const std::vector<std::uint32_t>& mask) {
  cv::Mat image(static_cast<int>(grid.height), static_cast<int>(grid.width), CV_8UC1);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      image.at<std::uint8_t>(static_cast<int>(grid.height - 1 - j), static_cast<int>(i)) =
          mask[grid.index(i, j)] ? 255 : 0;
    }
  }
  if (!cv::imwrite(path, image)) return make_error("cannot write " + path);
  return ok_status();
}

// The segment layer for people: never-seen cells dark grey, floor light grey, each class in its
// display colour; row 0 = the highest y.
Status write_segments(const std::string& path, const GridSpec& grid,
                      const std::vector<std::uint32_t>& segment,
                      const std::vector<ColourClass>& classes) {
  ImageRGB8 image(grid.width, grid.height);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::uint32_t v = segment[grid.index(i, j)];
      std::uint8_t* px = image.at(i, grid.height - 1 - j);
      std::array<std::uint8_t, 3> c{64, 64, 64};
      if (v == 1) c = {200, 200, 200};
      if (v >= 2 && v - 2 < classes.size()) c = classes[v - 2].display;
      std::copy(c.begin(), c.end(), px);
    }
  }
  return write_png(path, image);
}

nlohmann::json blobs_json(const std::vector<Blob>& blobs, const std::vector<ColourClass>& classes) {
  nlohmann::json list = nlohmann::json::array();
  for (const Blob& b : blobs) {
    list.push_back(
        {{"label", b.label},
         {"class",
          b.colour_class >= 0 ? classes[static_cast<std::size_t>(b.colour_class)].name : ""},
         {"cells", b.cells},
         {"area_m2", b.area},
         {"centroid", {b.cx, b.cy}},
         {"major_axis_m", b.major_axis},
         {"minor_axis_m", b.minor_axis},
         {"orientation_rad", b.orientation},
         {"bbox_cells", {b.i0, b.j0, b.i1, b.j1}}});
  }
  return list;
}

// The frames the clock-offset estimate compares: at most `max_frames`, in runs of consecutive
// frames spread over the recording (pairs are taken inside a run), each read once.
struct OffsetFrames {
  std::vector<ImageRGB8> images;
  std::vector<localize::OffsetFrame> frames;
};

OffsetFrames offset_frames(const SensorFrames& sensor, std::size_t max_frames, std::size_t run) {
  OffsetFrames out;
  const std::size_t n = sensor.frames.size();
  std::vector<std::size_t> picked;
  if (n <= max_frames) {
    for (std::size_t f = 0; f < n; ++f) picked.push_back(f);
  } else {
    const std::size_t runs = std::max<std::size_t>(1, max_frames / run);
    for (std::size_t r = 0; r < runs; ++r) {
      const std::size_t first = (n - run) * r / std::max<std::size_t>(1, runs - 1);
      for (std::size_t f = first; f < first + run && f < n; ++f) picked.push_back(f);
    }
  }
  out.images.reserve(picked.size());
  std::vector<const SensorFrame*> kept;
  for (std::size_t f : picked) {
    auto image = read_image_rgb8(sensor.frames[f].file);
    if (!image) continue;  // the mapping loop reports it
    out.images.push_back(std::move(*image));
    kept.push_back(&sensor.frames[f]);
  }
  for (std::size_t i = 0; i < kept.size(); ++i) {
    localize::OffsetFrame frame;
    frame.image = out.images[i];
    frame.stamp = kept[i]->stamp;
    if (kept[i]->body) frame.body = *kept[i]->body;
    out.frames.push_back(std::move(frame));
  }
  return out;
}

nlohmann::json offset_json(const localize::ClockOffsetEstimate& e,
                           const localize::SmoothingWindows& w) {
  return {{"sensor_to_mocap_offset_s", e.offset_s},
          {"smoothing_half_window_s", {{"position", w.position_s}, {"rotation", w.rotation_s}}},
          {"sigma_s", e.sigma_s},
          {"pairs", e.pairs},
          {"points", e.points},
          {"dropped_points", e.dropped_points},
          {"coarse", {{"offsets_s", e.coarse_offsets}, {"cost", e.coarse_cost}}},
          {"fine", {{"offsets_s", e.fine_offsets}, {"cost", e.fine_cost}}}};
}

}  // namespace

int run_map_camera(const MapCameraOptions& o) {
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("--grid: {}", grid.message());
    return 2;
  }
  if (o.classes.empty()) {
    spdlog::error(
        "map camera: --classes FILE is required (the colour thresholds; write them "
        "with stepmap segment learn)");
    return 2;
  }
  auto classes = read_colour_classes(o.classes);
  if (!classes) {
    spdlog::error("map camera: {}", classes.message());
    return 2;
  }
  GridSpec occupancy_grid = *grid;
  if (o.occupancy_resolution > 0) {
    auto g = grid_from_extent(grid->x0, grid->y0, grid->width_m(), grid->height_m(),
                              o.occupancy_resolution);
    if (!g) {
      spdlog::error("--occupancy-res: {}", g.message());
      return 2;
    }
    occupancy_grid = *g;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("map camera: {}", recording.message());
    return 2;
  }
  const bool auto_offset = o.time_offset == "auto";
  double time_offset = 0;
  if (!auto_offset) {
    char* end = nullptr;
    time_offset = std::strtod(o.time_offset.c_str(), &end);
    if (o.time_offset.empty() || *end != '\0' || !std::isfinite(time_offset)) {
      spdlog::error("--time-offset: '{}' is neither seconds nor auto", o.time_offset);
      return 2;
    }
  } else if (!(o.time_offset_range > 0) || !std::isfinite(o.time_offset_range)) {
    spdlog::error("--time-offset-range: must be positive seconds");
    return 2;
  }
  SensorFramesOptions frames_options;
  frames_options.sensor = o.sensor;
  frames_options.kinds = {"camera"};
  frames_options.offset_s = time_offset;
  if (o.body_mask && !recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) {
      spdlog::error("map camera: {}", model.message());
      return 2;
    }
    frames_options.robot = std::move(*model);
  }
  auto sensor = sensor_frames(*recording, frames_options);
  if (!sensor) {
    spdlog::error("map camera: {}", sensor.message());
    return 2;
  }
  std::optional<localize::ClockOffsetEstimate> estimate;
  localize::SmoothingWindows smoothing;
  if (auto_offset) {
    if (!sensor->body_track) {
      spdlog::error("map camera: --time-offset auto needs a camera on a mocap body; '{}' is fixed",
                    sensor->sensor.name);
      return 2;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const OffsetFrames offset_input = offset_frames(*sensor, 180, 30);
    localize::ClockOffsetOptions offset_options;
    offset_options.half_range_s = o.time_offset_range;
    std::optional<OccupancyGrid> raised;
    if (!o.height_map.empty()) {
      auto heights = read_height_map(o.height_map);
      if (!heights) {
        spdlog::error("map camera: --height: {}", heights.message());
        return 2;
      }
      raised = OccupancyGrid::filled(heights->grid, kOccFree);
      std::size_t cells = 0;
      for (std::size_t c = 0; c < heights->height.size(); ++c) {
        if (heights->height[c] > 0.02f) {
          raised->cells[c] = kOccOccupied;
          ++cells;
        }
      }
      inflate_occupied(*raised, 0.05);
      std::printf("clock offset: %zu height-map cells above 2 cm left out, grown by 5 cm\n", cells);
      offset_options.off_floor = [&raised](double x, double y) {
        const GridSpec& g = raised->grid;
        const double fi = std::floor((x - g.x0) / g.resolution);
        const double fj = std::floor((y - g.y0) / g.resolution);
        if (fi < 0 || fj < 0 || fi >= g.width || fj >= g.height) return false;
        return raised->at(static_cast<std::uint32_t>(fi), static_cast<std::uint32_t>(fj)) ==
               kOccOccupied;
      };
    }
    offset_options.body_margin_m = o.body_margin + 0.02;
    const localize::PoseHistory& track = *sensor->body_track;
    const Pose T_body_sensor = sensor->T_body_sensor;
    // The estimate compares frames placed on the smoothed track. Interpolated, the marker noise
    // would put a ripple at the mocap's period into the disagreement: when the rates divide,
    // every frame falls at the same phase between two mocap frames. Marker noise moves a head's
    // rotation far more than its centre (1 mrad is 2 mm on the floor 2 m away), so position and
    // rotation each get the window that predicts held-out mocap frames best.
    auto windows = track.choose_smoothing_windows();
    if (!windows) {
      spdlog::error("map camera: --time-offset auto: {}", windows.message());
      return 1;
    }
    std::printf(
        "head track smoothing (cross-validated): position +- %.0f ms, rotation +- %.0f ms\n",
        1e3 * windows->position_s, 1e3 * windows->rotation_s);
    auto e = localize::estimate_clock_offset(
        sensor->calibration.camera, offset_input.frames,
        [&](double t_mocap) -> Result<Pose> {
          auto T = track.smoothed_at_mocap_time(t_mocap, windows->position_s, windows->rotation_s);
          if (!T) return T.error();
          return *T * T_body_sensor;
        },
        offset_options);
    if (!e) {
      spdlog::error("map camera: --time-offset auto: {}", e.message());
      return 1;
    }
    std::printf(
        "clock offset (auto): %.2f ms +- %.2f ms from %zu frame pairs, %zu floor points (%zu "
        "dropped), %.1f s\n",
        1e3 * e->offset_s, 1e3 * e->sigma_s, e->pairs, e->points, e->dropped_points,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    frames_options.offset_s = e->offset_s;
    estimate = std::move(*e);
    smoothing = *windows;
    sensor = sensor_frames(*recording, frames_options);
    if (!sensor) {
      spdlog::error("map camera: {}", sensor.message());
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    spdlog::error("map camera: cannot create {}: {}", o.out, ec.message());
    return 2;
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
  auto maps = mapping::create_map_builder("vulkan", map_settings);
  if (!maps) {
    spdlog::error("map camera: {}", maps.message());
    return 1;
  }
  mapping::MapBuilder& map_builder = **maps;
  std::size_t merged = 0, skipped = 0;
  std::uint64_t bytes_up = 0;
  const auto start = std::chrono::steady_clock::now();
  for (const SensorFrame& frame : sensor->frames) {
    auto image = read_image_rgb8(frame.file);
    if (!image) {
      spdlog::warn("frame {}: {}; skipped", frame.index, image.message());
      ++skipped;
      continue;
    }
    if (!frame.T_world_sensor || !frame.body) {
      spdlog::warn("frame {}: {}; skipped", frame.index,
                   !frame.T_world_sensor ? frame.T_world_sensor.message() : frame.body.message());
      ++skipped;
      continue;
    }
    const mapping::CameraInput input{0, *image, *frame.T_world_sensor};
    mapping::MapFrame map_frame;
    map_frame.index = frame.index;
    map_frame.body = *frame.body;
    map_frame.images = {&input, 1};
    if (Status s = map_builder.update(map_frame); !s) {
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
  }
  if (merged == 0) {
    spdlog::error("map camera: no frame could be mapped ({} skipped)", skipped);
    return 1;
  }
  mapping::MapRequest want;
  want.occupancy = want.obstacles = want.segments = want.mosaic = true;
  if (Status s = map_builder.fetch(want); !s) {
    spdlog::error("map camera: the maps could not be read back: {}", s.message());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const mapping::MapOutputs& maps_out = map_builder.outputs();
  const FloorMosaic& floor = maps_out.mosaic;
  const std::vector<std::uint32_t> mask = mapping::obstacle_cells(maps_out.obstacle_words, *grid);
  const std::vector<std::uint32_t>& segment = maps_out.segments;
  std::uint32_t count = 0;
  const auto runs = label_packed_runs(maps_out.obstacle_words, grid->width, grid->height, count);
  const std::vector<Blob> blobs = blob_moments(runs, count, *grid, segment);
  const fs::path out(o.out);
  Status written = write_png((out / "mosaic.png").string(), mosaic_to_image(floor));
  if (written) written = write_grid_mask((out / "obstacles.png").string(), *grid, mask);
  if (written) written = write_segments((out / "segments.png").string(), *grid, segment, *classes);
  if (written) written = write_occupancy_map((out / "occupancy.yaml").string(), maps_out.occupancy);
  if (written) {
    std::ofstream json(out / "blobs.json");
    json << blobs_json(blobs, *classes).dump(2) << "\n";
    if (!json) written = make_error("cannot write " + (out / "blobs.json").string());
  }
  if (written && estimate) {
    std::ofstream json(out / "clock_offset.json");
    json << offset_json(*estimate, smoothing).dump(2) << "\n";
    if (!json) written = make_error("cannot write " + (out / "clock_offset.json").string());
  }
  if (!written) {
    spdlog::error("map camera: {}", written.message());
    return 1;
  }
  std::printf(
      "%zu frames mapped, %zu skipped, %.1f ms per frame on %s; %llu bytes up per frame; %zu of "
      "%zu cells seen, %u blobs\nwrote %s\n",
      merged, skipped, 1000.0 * seconds / static_cast<double>(merged), map_builder.label().c_str(),
      static_cast<unsigned long long>(bytes_up), floor.seen_cells(), floor.grid.cell_count(), count,
      o.out.c_str());
  return 0;
}

}  // namespace stepmap::apps
