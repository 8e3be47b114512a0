#include "stepmap/core/height_map.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

Result<HeightMap> read_height_map_unguarded(const std::string& yaml_path) {
  auto text = read_text_file(yaml_path, kMaxYamlFileBytes);
  if (!text) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return make_error(yaml_path + ": cannot read height-map YAML: " + e.what());
  }
  if (!root.IsMap()) return make_error(yaml_path + ": not a height-map YAML (expected a mapping)");
  double resolution = 0;
  std::vector<double> origin;
  std::string image;
  try {
    if (!root["resolution"]) return make_error(yaml_path + ": missing field 'resolution'");
    if (!root["origin"]) return make_error(yaml_path + ": missing field 'origin'");
    resolution = root["resolution"].as<double>();
    origin = root["origin"].as<std::vector<double>>();
    if (root["layers"] && root["layers"]["height"]) {
      image = root["layers"]["height"].as<std::string>();
    } else if (root["image"]) {
      image = root["image"].as<std::string>();
    } else {
      return make_error(yaml_path + ": missing field 'layers: height' (or 'image')");
    }
  } catch (const YAML::Exception& e) {
    return make_error(yaml_path + ": a field has the wrong type (line " +
                      std::to_string(e.mark.line + 1) + "): " + e.what());
  }
  if (origin.size() != 3) return make_error(yaml_path + ": 'origin' must be [x, y, yaw]");
  if (std::abs(origin[2]) > 1e-9)
    return make_error(yaml_path + ": rotated origins are not supported");
  std::filesystem::path path(image);
  if (path.is_relative()) path = std::filesystem::path(yaml_path).parent_path() / path;
  cv::Mat img;  // a float32 TIFF (Conventions/Map files): no other decoder is tried
  STEPMAP_TRY(decode_image_file(path.string(), kImageTiff, cv::IMREAD_UNCHANGED, img));
  if (img.type() != CV_32FC1)
    return make_error(path.string() + ": height image must be float32, one channel");
  GridSpec grid{origin[0], origin[1], resolution, static_cast<std::uint32_t>(img.cols),
                static_cast<std::uint32_t>(img.rows)};
  STEPMAP_TRY(validate(grid));
  HeightMap map = HeightMap::filled(grid, 0.0f);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    const float* row = img.ptr<float>(static_cast<int>(grid.height - 1 - j));
    for (std::uint32_t i = 0; i < grid.width; ++i) map.at(i, j) = row[i];
  }
  return map;
}

}  // namespace

Result<HeightMap> read_height_map(const std::string& yaml_path) {
  return guard_reader(yaml_path, [&] { return read_height_map_unguarded(yaml_path); });
}

Status write_height_map(const std::string& yaml_path, const HeightMap& map) {
  STEPMAP_TRY(validate(map.grid));
  if (map.height.size() != map.grid.cell_count()) return make_error("height map size mismatch");
  const std::filesystem::path tiff = std::filesystem::path(yaml_path).replace_extension(".tiff");
  cv::Mat img(static_cast<int>(map.grid.height), static_cast<int>(map.grid.width), CV_32FC1);
  for (std::uint32_t j = 0; j < map.grid.height; ++j) {
    float* row = img.ptr<float>(static_cast<int>(map.grid.height - 1 - j));
    for (std::uint32_t i = 0; i < map.grid.width; ++i) row[i] = map.at(i, j);
  }
  // The image first and the YAML that names it last, each whole (core/atomic_file.h).
  STEPMAP_TRY(write_atomically(tiff.string(), [&](const std::string& temporary) -> Status {
    if (!cv::imwrite(temporary, img))
      return make_error(tiff.string() + ": cannot write height TIFF");
    return ok_status();
  }));
  std::ostringstream text;
  text << "image: " << tiff.filename().string() << "\nresolution: " << map.grid.resolution
       << "\norigin: [" << map.grid.x0 << ", " << map.grid.y0
       << ", 0.0]\nlayers:\n  height: " << tiff.filename().string() << "\n";
  return write_text_atomically(yaml_path, text.str());
}

}  // namespace stepmap
