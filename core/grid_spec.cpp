#include "stepmap/core/grid_spec.h"

#include <algorithm>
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

namespace {

std::vector<std::array<std::int32_t, 2>> cover_axis(double fine0, double fine_res,
                                                    std::uint32_t fine_n, double coarse0,
                                                    double coarse_res, std::uint32_t coarse_n) {
  std::vector<std::array<std::int32_t, 2>> out(coarse_n);
  const auto n = static_cast<std::int64_t>(fine_n);
  for (std::uint32_t c = 0; c < coarse_n; ++c) {
    const double a = coarse0 + c * coarse_res, b = a + coarse_res;
    // Fine centres fine0 + (i + 0.5) r in [a, b).
    auto first = static_cast<std::int64_t>(std::ceil((a - fine0) / fine_res - 0.5));
    auto last = static_cast<std::int64_t>(std::ceil((b - fine0) / fine_res - 0.5)) - 1;
    first = std::max<std::int64_t>(first, 0);
    last = std::min<std::int64_t>(last, n - 1);
    if (first > last) {
      const auto under =
          static_cast<std::int64_t>(std::floor((a + 0.5 * coarse_res - fine0) / fine_res));
      first = last = under;
      if (under < 0 || under >= n) {
        first = 1;
        last = 0;
      }
    }
    out[c] = {static_cast<std::int32_t>(first), static_cast<std::int32_t>(last)};
  }
  return out;
}

}  // namespace

CellCover cell_cover(const GridSpec& fine, const GridSpec& coarse) {
  return {
      cover_axis(fine.x0, fine.resolution, fine.width, coarse.x0, coarse.resolution, coarse.width),
      cover_axis(fine.y0, fine.resolution, fine.height, coarse.y0, coarse.resolution,
                 coarse.height)};
}

}  // namespace stepmap
