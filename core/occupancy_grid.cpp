#include "core/occupancy_grid.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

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

Result<OccupancyGrid> read_occupancy_map(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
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
  const int negate = root["negate"] ? root["negate"].as<int>(0) : 0;
  const double occupied_thresh =
      root["occupied_thresh"] ? root["occupied_thresh"].as<double>(0.65) : 0.65;
  const double free_thresh = root["free_thresh"] ? root["free_thresh"].as<double>(0.196) : 0.196;
  if (root["mode"] && root["mode"].as<std::string>("") != "trinary") {
    return make_error(yaml_path + ": only map_server's 'trinary' mode is supported");
  }
  if (!(free_thresh >= 0 && free_thresh < occupied_thresh && occupied_thresh <= 1)) {
    return make_error(yaml_path +
                      ": thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }

  std::filesystem::path image_path(*image);
  if (image_path.is_relative())
    image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  cv::Mat img;
  try {
    img = cv::imread(image_path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return make_error(image_path.string() + ": cannot decode map image: " + e.what());
  }
  if (img.empty()) return make_error(image_path.string() + ": map image missing or unreadable");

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
  if (!cv::imwrite(pgm.string(), img)) return make_error(pgm.string() + ": cannot write map image");
  std::ofstream out(yaml_path);
  out << "image: " << pgm.filename().string() << "\nresolution: " << map.grid.resolution
      << "\norigin: [" << map.grid.x0 << ", " << map.grid.y0 << ", 0.0]\nnegate: 0\n"
      << "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
  if (!out) return make_error(yaml_path + ": cannot write map YAML");
  return ok_status();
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
