#include "core/grid_spec.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace stepmap {

Status validate(const GridSpec& grid) {
  if (!std::isfinite(grid.x0) || !std::isfinite(grid.y0)) {
    return make_error("grid origin must be finite, got " + to_string(grid));
  }
  if (!(grid.resolution > 0.0) || !std::isfinite(grid.resolution)) {
    return make_error("grid resolution must be positive and finite, got " + to_string(grid));
  }
  if (grid.width == 0 || grid.height == 0 || grid.width > kMaxGridSide ||
      grid.height > kMaxGridSide) {
    return make_error("grid must have 1.." + std::to_string(kMaxGridSide) +
                      " cells per side, got " + to_string(grid));
  }
  return ok_status();
}

Result<GridSpec> grid_from_extent(double x0, double y0, double width_m, double height_m,
                                  double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    return make_error("grid resolution must be positive and finite");
  }
  if (!(width_m > 0.0) || !(height_m > 0.0) || !std::isfinite(width_m) ||
      !std::isfinite(height_m)) {
    return make_error("grid extent must be positive and finite");
  }
  const double cells_x = std::round(width_m / resolution);
  const double cells_y = std::round(height_m / resolution);
  if (cells_x < 1.0 || cells_y < 1.0 || cells_x > kMaxGridSide || cells_y > kMaxGridSide) {
    return make_error("grid of " + std::to_string(cells_x) + " x " + std::to_string(cells_y) +
                      " cells is outside 1.." + std::to_string(kMaxGridSide) + " per side");
  }
  GridSpec grid{x0, y0, resolution, static_cast<std::uint32_t>(cells_x),
                static_cast<std::uint32_t>(cells_y)};
  STEPMAP_TRY(validate(grid));
  return grid;
}

Result<GridSpec> parse_grid(std::string_view text) {
  std::vector<double> values;
  std::string field;
  std::stringstream stream{std::string(text)};
  while (std::getline(stream, field, ',')) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end == field.c_str() || *end != '\0') {
      return make_error("--grid: '" + field +
                        "' is not a number (expected x0,y0,width_m,height_m,res)");
    }
    values.push_back(v);
  }
  if (values.size() != 5) {
    return make_error("--grid expects 5 comma-separated numbers x0,y0,width_m,height_m,res; got " +
                      std::to_string(values.size()));
  }
  return grid_from_extent(values[0], values[1], values[2], values[3], values[4]);
}

std::string to_string(const GridSpec& grid) {
  std::ostringstream out;
  out << "GridSpec{origin=(" << grid.x0 << ", " << grid.y0 << "), res=" << grid.resolution
      << ", cells=" << grid.width << "x" << grid.height << "}";
  return out.str();
}

}  // namespace stepmap
