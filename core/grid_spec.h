#pragma once
// GridSpec: the floor grid every map and kernel shares (DESIGN.md, Conventions/Grids).
// Cell (i, j) covers [x0 + i*res, x0 + (i+1)*res) x [y0 + j*res, y0 + (j+1)*res) and is sampled
// at its centre; in memory row j = 0 is the lowest y, cells are stored row-major (index j*W + i).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap {

// The stamp of a cell no frame has seen, in every last-seen layer (the mosaic's, the height
// map's): frame indices count up from 0, so it is never a frame's.
inline constexpr std::uint32_t kNeverSeen = std::numeric_limits<std::uint32_t>::max();

struct GridSpec {
  double x0 = 0.0;           // world x of cell (0, 0)'s lower-left corner [m]
  double y0 = 0.0;           // world y of cell (0, 0)'s lower-left corner [m]
  double resolution = 0.0;   // cell edge [m]
  std::uint32_t width = 0;   // cells along x
  std::uint32_t height = 0;  // cells along y

  std::size_t cell_count() const { return std::size_t{width} * height; }
  double cell_centre_x(std::uint32_t i) const { return x0 + (i + 0.5) * resolution; }
  double cell_centre_y(std::uint32_t j) const { return y0 + (j + 0.5) * resolution; }
  std::size_t index(std::uint32_t i, std::uint32_t j) const { return std::size_t{j} * width + i; }
  double width_m() const { return width * resolution; }
  double height_m() const { return height * resolution; }
  bool operator==(const GridSpec&) const = default;  // the same cells, exactly
};

// A box of cells, inclusive on both ends; empty when i0 > i1 or j0 > j1. What changed in a map
// between two frames, handed on so that whoever keeps a copy redoes only that.
struct CellBox {
  std::uint32_t i0 = 1, j0 = 1, i1 = 0, j1 = 0;

  static CellBox all(const GridSpec& g) { return {0, 0, g.width - 1, g.height - 1}; }
  bool empty() const { return i0 > i1 || j0 > j1; }
  void add(std::uint32_t i, std::uint32_t j) {
    if (empty()) {
      *this = {i, j, i, j};
      return;
    }
    i0 = i < i0 ? i : i0;
    j0 = j < j0 ? j : j0;
    i1 = i > i1 ? i : i1;
    j1 = j > j1 ? j : j1;
  }
  void add(const CellBox& b) {
    if (b.empty()) return;
    add(b.i0, b.j0);
    add(b.i1, b.j1);
  }
  // Grown by r cells on every side, clipped to the grid; empty stays empty.
  CellBox grown(std::uint32_t r, const GridSpec& g) const {
    if (empty()) return *this;
    return {i0 > r ? i0 - r : 0, j0 > r ? j0 - r : 0, g.width - 1 - i1 > r ? i1 + r : g.width - 1,
            g.height - 1 - j1 > r ? j1 + r : g.height - 1};
  }
  bool operator==(const CellBox&) const = default;
};

// Largest grid any kernel accepts on a side: keeps cell indices and group counts well inside
// 32-bit arithmetic and the 65535 workgroups-per-dimension minimum of Vulkan.
inline constexpr std::uint32_t kMaxGridSide = 16384;

// Checks finite origin, positive finite resolution, 1..kMaxGridSide cells per side.
Status validate(const GridSpec& grid);

// From an extent in metres: cells = round(extent / res), as the --grid option defines.
Result<GridSpec> grid_from_extent(double x0, double y0, double width_m, double height_m,
                                  double resolution);

// Parses the command-line form "x0,y0,width_m,height_m,res".
Result<GridSpec> parse_grid(std::string_view text);

std::string to_string(const GridSpec& grid);

// Which cells of `fine` each cell of `coarse` gathers when a layer is resampled to another grid:
// per coarse column, the fine columns whose centres lie in it, [first, last] (clamped to the
// grid); a coarse column with none (a finer grid, or past the fine grid's edge) takes the fine
// column under its centre, and (1, 0) when even that is off the grid. `rows` likewise. Computed
// once per grid pair, shared by the occupancy kernel's host wrapper and its reference.
struct CellCover {
  std::vector<std::array<std::int32_t, 2>> columns, rows;
};
CellCover cell_cover(const GridSpec& fine, const GridSpec& coarse);

}  // namespace stepmap
