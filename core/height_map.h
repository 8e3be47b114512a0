#pragma once
// 2.5D height maps: metres above the floor per cell, NaN where unknown, row j = 0 the lowest y.
// On disk: a float32 TIFF (row 0 = the highest y) plus a YAML with `image`, `resolution`,
// `origin` and `layers` (name -> file). DESIGN.md, Conventions/Map files.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"

namespace stepmap {

struct HeightMap {
  GridSpec grid{};
  std::vector<float> height;  // row-major; NaN = unknown

  static HeightMap filled(const GridSpec& g, float value) {
    return HeightMap{g, std::vector<float>(g.cell_count(), value)};
  }
  float at(std::uint32_t i, std::uint32_t j) const { return height[grid.index(i, j)]; }
  float& at(std::uint32_t i, std::uint32_t j) { return height[grid.index(i, j)]; }
};

Result<HeightMap> read_height_map(const std::string& yaml_path);
// Writes `<stem>.tiff` (the height layer) and `<stem>.yaml`.
Status write_height_map(const std::string& yaml_path, const HeightMap& map);

}  // namespace stepmap
