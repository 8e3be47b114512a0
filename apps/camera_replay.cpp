#include "stepmap/apps/camera_replay.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/html_page.h"
#include "stepmap/apps/replay_frame.h"
#include "stepmap/core/blobs.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/map_picture.h"
#include "stepmap/core/occupancy_grid.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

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

OffsetFrames offset_frames(const localize::SensorFrames& sensor, std::size_t max_frames,
                           std::size_t run) {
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
  std::vector<const localize::SensorFrame*> kept;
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

int estimate_time_offset(const MapCameraOptions& o, const localize::SensorFrames& sensor,
                         ClockOffsetRun& run) {
  const auto t0 = std::chrono::steady_clock::now();
  const OffsetFrames offset_input = offset_frames(sensor, 180, 30);
  localize::ClockOffsetOptions offset_options;
  offset_options.half_range_s = o.time_offset_range;
  std::optional<OccupancyGrid> raised;
  if (!o.height_map.empty()) {
    auto heights = read_height_map(o.height_map);
    if (!heights) {
      spdlog::error("map camera: --height: {}", heights.message());
      return kExitUsage;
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
  const localize::PoseHistory& track = *sensor.body_track;
  const Pose T_body_sensor = sensor.T_body_sensor;
  // The estimate compares frames placed on the smoothed track. Interpolated, the marker noise
  // would put a ripple at the mocap's period into the disagreement: when the rates divide,
  // every frame falls at the same phase between two mocap frames. Marker noise moves a head's
  // rotation far more than its centre (1 mrad is 2 mm on the floor 2 m away), so position and
  // rotation each get the window that predicts held-out mocap frames best.
  auto windows = track.choose_smoothing_windows();
  if (!windows) {
    spdlog::error("map camera: --time-offset auto: {}", windows.message());
    return kExitNotMet;
  }
  std::printf("head track smoothing (cross-validated): position +- %.0f ms, rotation +- %.0f ms\n",
              1e3 * windows->position_s, 1e3 * windows->rotation_s);
  auto e = localize::estimate_clock_offset(
      sensor.calibration.camera, offset_input.frames,
      [&](double t_mocap) -> Result<Pose> {
        auto T = track.smoothed_at_mocap_time(t_mocap, windows->position_s, windows->rotation_s);
        if (!T) return T.error();
        return *T * T_body_sensor;
      },
      offset_options);
  if (!e) {
    spdlog::error("map camera: --time-offset auto: {}", e.message());
    return kExitNotMet;
  }
  std::printf(
      "clock offset (auto): %.2f ms +- %.2f ms from %zu frame pairs, %zu floor points (%zu "
      "dropped), %.1f s\n",
      1e3 * e->offset_s, 1e3 * e->sigma_s, e->pairs, e->points, e->dropped_points,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  run.estimate = std::move(*e);
  run.smoothing = *windows;
  return kExitOk;
}

int replay_camera_frames(const localize::SensorFrames& sensor, mapping::MapBuilder& map_builder,
                         ReplayCount& count) {
  const auto start = std::chrono::steady_clock::now();
  for (const localize::SensorFrame& frame : sensor.frames) {
    auto image = read_image_rgb8(frame.file);
    if (!image) {
      spdlog::warn("frame {}: {}; skipped", frame.index, image.message());
      ++count.skipped;
      continue;
    }
    if (!frame.T_world_sensor || !frame.body) {
      spdlog::warn("frame {}: {}; skipped", frame.index,
                   !frame.T_world_sensor ? frame.T_world_sensor.message() : frame.body.message());
      ++count.skipped;
      continue;
    }
    const mapping::CameraInput input{0, *image, *frame.T_world_sensor};
    mapping::MapFrame map_frame;
    map_frame.index = frame.index;
    map_frame.body = *frame.body;
    map_frame.images = {&input, 1};
    if (map_or_skip(map_builder, map_frame, {}, count) == FrameFate::Lost) return kExitEnvironment;
  }
  if (count.merged == 0) {
    spdlog::error("map camera: no frame could be mapped ({} skipped)", count.skipped);
    return kExitUsage;
  }
  mapping::MapRequest want;
  want.occupancy = want.obstacles = want.segments = want.mosaic = true;
  if (Status s = map_builder.fetch(want); !s) {
    spdlog::error("map camera: the maps could not be read back: {}", s.message());
    return kExitEnvironment;
  }
  count.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return kExitOk;
}

Status write_camera_maps(const std::string& out_folder, const mapping::MapOutputs& maps,
                         const GridSpec& grid, const std::vector<ColourClass>& classes,
                         const ClockOffsetRun* offset, std::uint32_t& blob_count) {
  const mapping::MapOutputs& maps_out = maps;
  const FloorMosaic& floor = maps_out.mosaic;
  const std::vector<std::uint32_t> mask = mapping::obstacle_cells(maps_out.obstacle_words, grid);
  const std::vector<std::uint32_t>& segment = maps_out.segments;
  std::uint32_t& count = blob_count;
  const auto runs = label_packed_runs(maps_out.obstacle_words, grid.width, grid.height, count);
  const std::vector<Blob> blobs = blob_moments(runs, count, grid, segment);
  const fs::path out(out_folder);
  Status written = write_png((out / "mosaic.png").string(), mosaic_to_image(floor));
  if (written) written = write_grid_mask((out / "obstacles.png").string(), grid, mask);
  if (written) written = write_segments((out / "segments.png").string(), grid, segment, classes);
  if (written) written = write_occupancy_map((out / "occupancy.yaml").string(), maps_out.occupancy);
  if (written) written = write_occupancy_png((out / "occupancy.png").string(), maps_out.occupancy);
  if (written) {
    HtmlPage page;
    page.title = "stepmap map camera";
    page.summary = std::to_string(floor.seen_cells()) + " of " +
                   std::to_string(floor.grid.cell_count()) + " floor cells seen; " +
                   std::to_string(count) + " obstacle blobs (blobs.json)";
    page.images = {{"mosaic.png", "the floor mosaic, north up"},
                   {"occupancy.png", "the occupancy grid (occupancy.yaml and .pgm are the data)"},
                   {"obstacles.png", "the obstacle mask after the opening"},
                   {"segments.png", "the colour classes, each in its display colour"}};
    written = write_html((out / "index.html").string(), page);
  }
  if (written) {
    std::ofstream json(out / "blobs.json");
    json << blobs_json(blobs, classes).dump(2) << "\n";
    if (!json) written = make_error("cannot write " + (out / "blobs.json").string());
  }
  if (written && offset) {
    std::ofstream json(out / "clock_offset.json");
    json << offset_json(offset->estimate, offset->smoothing).dump(2) << "\n";
    if (!json) written = make_error("cannot write " + (out / "clock_offset.json").string());
  }
  return written;
}

}  // namespace stepmap::apps
