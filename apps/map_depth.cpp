#include "stepmap/apps/map_depth.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "stepmap/apps/depth_replay.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/html_page.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/map_picture.h"
#include "stepmap/core/point_cloud.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

int run_map_depth(const MapDepthOptions& o) {
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("--grid: {}", grid.message());
    return kExitUsage;
  }
  if (o.recording.empty() == o.tum.empty()) {
    spdlog::error("map depth: give either --recording DIR or --tum DIR");
    return kExitUsage;
  }
  auto source = depth_source(o);
  if (!source) {
    spdlog::error("{}", source.message());
    return kExitUsage;
  }
  const CameraCalibration* calibration = &source->calibration;
  const bool tof = source->tof;
  if (!tof && !(calibration->depth_scale > 0)) {
    spdlog::error(
        "map depth: the depth camera's calibration has no depth_scale (counts per metre)");
    return kExitUsage;
  }

  mapping::MapSettings map_settings;
  map_settings.grid = *grid;
  mapping::RangeSensor range;
  if (int code = depth_range_sensor(o, *source, range); code != kExitOk) return code;
  map_settings.ranges = {std::move(range)};
  map_settings.cumulative = o.cumulative;
  if (o.median < 0 || o.median > 2) {
    spdlog::error("map depth: --median must be 0, 1 or 2");
    return kExitUsage;
  }
  map_settings.median_radius = static_cast<std::uint32_t>(o.median);
  map_settings.median_min_known = o.median == 1 ? 5u : (o.median == 2 ? 13u : 0u);
  map_settings.device = o.device;
  if (auto checked = mapping::checked_settings(map_settings); !checked) {
    spdlog::error("map depth: {}", checked.message());
    return kExitUsage;
  }
  // Settings checked, what is left to fail is the device.
  auto maps = mapping::create_map_builder("vulkan", map_settings);
  if (!maps) {
    spdlog::error("map depth: {}", maps.message());
    return kExitEnvironment;
  }
  mapping::MapBuilder& map_builder = **maps;
  // The output folder first, so an unwritable one fails before any work; it is moved into place
  // only when a frame was merged.
  auto folder = OutputFolder::create(o.out);
  if (!folder) {
    spdlog::error("map depth: {}", folder.message());
    return kExitUsage;
  }
  std::optional<PlyWriter> ply;
  if (o.ply != "-") {
    const std::string path = o.ply.empty() ? folder->file("points.ply") : o.ply;
    auto writer = PlyWriter::open(path);
    if (!writer) {
      spdlog::error("{}", writer.message());
      return kExitUsage;
    }
    ply = std::move(*writer);
  }
  ReplayCount count;
  if (int code = replay_depth_frames(*source, map_builder, ply ? &*ply : nullptr, count);
      code != kExitOk)
    return code;
  const HeightMap& heights = map_builder.outputs().heights;
  std::size_t known = 0;
  for (float h : heights.height) known += std::isfinite(h) ? 1 : 0;
  if (ply) {
    if (auto closed = ply->close(); !closed) {
      spdlog::error("{}", closed.message());
      return kExitEnvironment;
    }
  }
  // No frame merged: the frames or their poses were bad (every one was skipped, and said why).
  if (count.merged == 0) {
    spdlog::error("map depth: no frame was merged; nothing written");
    return kExitUsage;
  }
  const std::string yaml = folder->file("height.yaml");
  if (auto ok = write_height_map(yaml, heights); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  HtmlPage page;
  page.title = "stepmap map depth: " + (o.recording.empty() ? o.tum : o.recording);
  page.summary = std::to_string(count.merged) + " frames merged, " + std::to_string(count.skipped) +
                 " skipped; " + std::to_string(known) + " of " +
                 std::to_string(heights.height.size()) + " cells known, on " + map_builder.label();
  page.images = {{"height.png", "the height map (height.yaml and height.tiff are the data)"}};
  // The data are written; the picture and the page are for people, and a failure only warns.
  Status pictures = write_height_png(folder->file("height.png"), heights, -0.05f, 0.6f);
  if (pictures) pictures = write_html(folder->file("index.html"), page);
  if (!pictures) spdlog::warn("map depth: {}", pictures.message());
  if (auto moved = folder->commit(); !moved) {
    spdlog::error("map depth: {}", moved.message());
    return kExitEnvironment;
  }
  std::printf(
      "%zu frames merged, %zu skipped, %.1f ms per frame on %s; %llu bytes up per frame; %zu of "
      "%zu cells known\n"
      "wrote %s%s\n",
      count.merged, count.skipped, count.merged ? 1000.0 * count.seconds / count.merged : 0.0,
      map_builder.label().c_str(), static_cast<unsigned long long>(count.bytes_up), known,
      heights.height.size(), (folder->final_path() / "height.yaml").c_str(),
      ply ? (" and " + std::to_string(ply->count()) + " points as PLY").c_str() : "");
  return kExitOk;
}

}  // namespace stepmap::apps
