#include "stepmap/core/occupancy_grid.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

template <class T>
Result<T> field(const YAML::Node& root, const char* key, const std::string& path) {
  const YAML::Node node = root[key];
  if (!node) return make_error(path + ": missing field '" + key + "'");
  try {
    return node.as<T>();
  } catch (const YAML::Exception& e) {
    return make_error(path + ": field '" + key + "' (line " + std::to_string(node.Mark().line + 1) +
                      ") has the wrong type: " + e.what());
  }
}

}  // namespace

OccupancyGrid occupancy_from_values(const GridSpec& grid,
                                    const std::vector<std::uint32_t>& values) {
  OccupancyGrid g = OccupancyGrid::filled(grid, kOccUnknown);
  for (std::size_t i = 0; i < values.size() && i < g.cells.size(); ++i)
    g.cells[i] = values[i] == 100 ? kOccOccupied : (values[i] == 0 ? kOccFree : kOccUnknown);
  return g;
}

namespace {

// An optional field: `fallback` when absent, an error (not the fallback) when of the wrong type.
template <class T>
Result<T> optional_field(const YAML::Node& root, const char* key, const std::string& path,
                         T fallback) {
  return root[key] ? field<T>(root, key, path) : Result<T>(std::move(fallback));
}

Result<OccupancyGrid> read_occupancy_map_unguarded(const std::string& yaml_path) {
  auto text = read_text_file(yaml_path, kMaxYamlFileBytes);
  if (!text) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return make_error(yaml_path + ": cannot read map YAML: " + e.what());
  }
  if (!root.IsMap()) return make_error(yaml_path + ": not a map_server YAML (expected a mapping)");
  auto image = field<std::string>(root, "image", yaml_path);
  auto resolution = field<double>(root, "resolution", yaml_path);
  auto origin = field<std::vector<double>>(root, "origin", yaml_path);
  if (!image) return image.error();
  if (!resolution) return resolution.error();
  if (!origin) return origin.error();
  if (origin->size() != 3) return make_error(yaml_path + ": 'origin' must be [x, y, yaw]");
  if (std::abs((*origin)[2]) > 1e-9) {
    return make_error(yaml_path + ": rotated map origins (yaw != 0) are not supported");
  }
  // A value of the wrong type is an error, not the default (`negate: abc` is not 0).
  auto negate_field = optional_field<int>(root, "negate", yaml_path, 0);
  auto occupied_field = optional_field<double>(root, "occupied_thresh", yaml_path, 0.65);
  auto free_field = optional_field<double>(root, "free_thresh", yaml_path, 0.196);
  auto mode = optional_field<std::string>(root, "mode", yaml_path, "trinary");
  if (!negate_field) return negate_field.error();
  if (!occupied_field) return occupied_field.error();
  if (!free_field) return free_field.error();
  if (!mode) return mode.error();
  if (*negate_field != 0 && *negate_field != 1) {
    return make_error(yaml_path + ": field 'negate' must be 0 or 1");
  }
  const bool negate = *negate_field == 1;
  const double occupied_thresh = *occupied_field, free_thresh = *free_field;
  if (*mode != "trinary") {
    return make_error(yaml_path + ": only map_server's 'trinary' mode is supported");
  }
  if (!(free_thresh >= 0 && free_thresh < occupied_thresh && occupied_thresh <= 1)) {
    return make_error(yaml_path +
                      ": thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }

  std::filesystem::path image_path(*image);
  if (image_path.is_relative())
    image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  cv::Mat img;  // map_server's PGM, or PNG: no other decoder is tried
  STEPMAP_TRY(
      decode_image_file(image_path.string(), kImagePnm | kImagePng, cv::IMREAD_GRAYSCALE, img));

  GridSpec grid{(*origin)[0], (*origin)[1], *resolution, static_cast<std::uint32_t>(img.cols),
                static_cast<std::uint32_t>(img.rows)};
  STEPMAP_TRY(validate(grid));
  OccupancyGrid map = OccupancyGrid::filled(grid, kOccUnknown);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    const std::uint8_t* row = img.ptr<std::uint8_t>(static_cast<int>(grid.height - 1 - j));
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const double v = row[i];
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      map.at(i, j) = p > occupied_thresh ? kOccOccupied : p < free_thresh ? kOccFree : kOccUnknown;
    }
  }
  return map;
}

}  // namespace

Result<OccupancyGrid> read_occupancy_map(const std::string& yaml_path) {
  return guard_reader(yaml_path, [&] { return read_occupancy_map_unguarded(yaml_path); });
}

Status write_occupancy_map(const std::string& yaml_path, const OccupancyGrid& map) {
  STEPMAP_TRY(validate(map.grid));
  if (map.cells.size() != map.grid.cell_count()) return make_error("occupancy grid size mismatch");
  const std::filesystem::path yaml(yaml_path);
  const std::filesystem::path pgm = std::filesystem::path(yaml).replace_extension(".pgm");
  cv::Mat img(static_cast<int>(map.grid.height), static_cast<int>(map.grid.width), CV_8UC1);
  for (std::uint32_t j = 0; j < map.grid.height; ++j) {
    std::uint8_t* row = img.ptr<std::uint8_t>(static_cast<int>(map.grid.height - 1 - j));
    for (std::uint32_t i = 0; i < map.grid.width; ++i) {
      const std::int8_t v = map.at(i, j);
      row[i] = v < 0     ? 205
               : v >= 65 ? 0
               : v <= 19 ? 254
                         : static_cast<std::uint8_t>(255 - v * 255 / 100);
    }
  }
  // The image first and the YAML that names it last, each whole (core/atomic_file.h).
  STEPMAP_TRY(write_atomically(pgm.string(), [&](const std::string& temporary) -> Status {
    if (!cv::imwrite(temporary, img)) return make_error(pgm.string() + ": cannot write map image");
    return ok_status();
  }));
  std::ostringstream text;
  text << "image: " << pgm.filename().string() << "\nresolution: " << map.grid.resolution
       << "\norigin: [" << map.grid.x0 << ", " << map.grid.y0 << ", 0.0]\nnegate: 0\n"
       << "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
  return write_text_atomically(yaml_path, text.str());
}

void inflate_occupied(OccupancyGrid& map, double margin) {
  const GridSpec& g = map.grid;
  if (!(margin > 0)) return;
  const int r = static_cast<int>(std::ceil(margin / g.resolution));
  const std::vector<std::int8_t> before = map.cells;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      if (before[g.index(i, j)] != kOccOccupied) continue;
      for (int dj = -r; dj <= r; ++dj) {
        for (int di = -r; di <= r; ++di) {
          const long ii = static_cast<long>(i) + di, jj = static_cast<long>(j) + dj;
          if (ii < 0 || jj < 0 || ii >= g.width || jj >= g.height) continue;
          if (std::hypot(di, dj) * g.resolution > margin + 1e-9) continue;
          map.cells[g.index(static_cast<std::uint32_t>(ii), static_cast<std::uint32_t>(jj))] =
              kOccOccupied;
        }
      }
    }
  }
}

}  // namespace stepmap
