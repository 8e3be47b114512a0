#pragma once
// Small maps built in code for the planner tests and benchmarks.
#include <cmath>

#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"

namespace stepmap::test {

// A free room of w x h metres at `res`, origin (0, 0).
inline OccupancyGrid free_room(double w, double h, double res) {
  GridSpec g{0, 0, res, static_cast<std::uint32_t>(std::lround(w / res)),
             static_cast<std::uint32_t>(std::lround(h / res))};
  return OccupancyGrid::filled(g, kOccFree);
}

// Marks the axis-aligned box [x0, x1] x [y0, y1] with `value`; returns the changed cell box.
struct CellBox {
  std::uint32_t i0, j0, i1, j1;
};
inline CellBox mark(OccupancyGrid& m, double x0, double y0, double x1, double y1,
                    std::int8_t value) {
  const GridSpec& g = m.grid;
  CellBox box{g.width, g.height, 0, 0};
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const double cx = g.cell_centre_x(i), cy = g.cell_centre_y(j);
      if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1) {
        m.at(i, j) = value;
        box = {std::min(box.i0, i), std::min(box.j0, j), std::max(box.i1, i), std::max(box.j1, j)};
      }
    }
  }
  return box;
}

// The paper's lab room of the planner benchmarks: 4 m x 4 m at 1 cm, with two boxes on the
// diagonal from (0.5, 0.5) to (3.5, 3.5).
inline OccupancyGrid lab_room() {
  OccupancyGrid lab = free_room(4.0, 4.0, 0.01);
  mark(lab, 1.3, 1.0, 1.7, 1.6, kOccOccupied);
  mark(lab, 2.3, 2.4, 2.8, 2.9, kOccOccupied);
  return lab;
}

inline void raise(HeightMap& m, double x0, double y0, double x1, double y1, float height) {
  const GridSpec& g = m.grid;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const double cx = g.cell_centre_x(i), cy = g.cell_centre_y(j);
      if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1) m.at(i, j) = height;
    }
  }
}

}  // namespace stepmap::test
