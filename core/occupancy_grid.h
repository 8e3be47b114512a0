#pragma once
// Occupancy grids with nav_msgs/OccupancyGrid values (0 free .. 100 occupied, -1 unknown) in
// memory, row j = 0 the lowest y, and the map_server PGM + YAML format on disk (image row 0 = the
// highest y). DESIGN.md, Conventions/Map files.
#include <cstdint>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"

namespace stepmap {

inline constexpr std::int8_t kOccFree = 0;
inline constexpr std::int8_t kOccOccupied = 100;
inline constexpr std::int8_t kOccUnknown = -1;

struct OccupancyGrid {
  GridSpec grid{};
  std::vector<std::int8_t> cells;  // row-major, grid.cell_count() entries

  static OccupancyGrid filled(const GridSpec& g, std::int8_t value) {
    return OccupancyGrid{g, std::vector<std::int8_t>(g.cell_count(), value)};
  }
  std::int8_t at(std::uint32_t i, std::uint32_t j) const { return cells[grid.index(i, j)]; }
  std::int8_t& at(std::uint32_t i, std::uint32_t j) { return cells[grid.index(i, j)]; }
};

// The grid of the camera path's occupancy values (100 occupied, 0 free, anything else unknown;
// the kernels and the reference write 255 for unknown), a value a cell of `grid`.
OccupancyGrid occupancy_from_values(const GridSpec& grid, const std::vector<std::uint32_t>& values);

// Reads a map_server map: the YAML (`image`, `resolution`, `origin: [x, y, yaw]`, `negate`,
// `occupied_thresh`, `free_thresh`, optional `mode: trinary`) and the image it names, relative to
// the YAML's folder. A rotated origin (yaw != 0) is refused: GridSpec is axis-aligned.
Result<OccupancyGrid> read_occupancy_map(const std::string& yaml_path);

// Writes `<stem>.pgm` and `<stem>.yaml` (trinary: 0 occupied, 254 free, 205 unknown).
Status write_occupancy_map(const std::string& yaml_path, const OccupancyGrid& map);

// Occupied cells grown by `margin` metres (a disc about each occupied cell's centre): the safety
// margin a planner keeps from what a map says is occupied.
void inflate_occupied(OccupancyGrid& map, double margin);

}  // namespace stepmap
