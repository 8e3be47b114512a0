#pragma once
// The maps a plan runs on: an occupancy grid, a height map, or both (the camera's coloured floor
// obstacles are flat and absent from a height map; a box is in both). Each map keeps its own
// GridSpec; every query covers cells exactly, at each map's own resolution.
//
// What a cell is, for footholds and swings:
// When both maps are given they must share one GridSpec (the mapping paths write them so).
//
//   standable: free in the occupancy grid (< 50) if there is one, and of known height if there is
//              a height map. A sole may rest only on standable cells.
//   obstacle height H: the height map's value where known; else from the occupancy grid: free 0,
//              occupied 0 with `flat_obstacles` (coloured floor patches) or +inf, unknown +inf.
//              A swing or the legs may pass over a cell only if H <= foot height + clearance.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/footstep.h"
#include "stepmap/planner/geometry.h"

namespace stepmap::planner {

inline constexpr double kUnpassable = std::numeric_limits<double>::infinity();

struct Foothold {
  bool ok = false;
  double z = 0;                  // the sole rests on the highest cell under it
  const char* reason = nullptr;  // why not, when !ok
  // Not ok only because the heights under the sole spread too far (z is still their highest):
  // where the robot already stands, that is noise in the map, not a reason to stop.
  bool uneven = false;
};

class Terrain {
 public:
  // At least one map; `flat_obstacles`: occupied cells without height information are flat
  // (steppable over, never onto).
  static Result<Terrain> create(std::optional<OccupancyGrid> occupancy,
                                std::optional<HeightMap> heights, bool flat_obstacles = false);

  // The grid the heuristic runs on: the occupancy grid's if there is one, else the height map's.
  const GridSpec& primary_grid() const;
  const OccupancyGrid* occupancy() const { return occupancy_ ? &*occupancy_ : nullptr; }
  const HeightMap* heights() const { return heights_ ? &*heights_ : nullptr; }
  OccupancyGrid* mutable_occupancy() { return occupancy_ ? &*occupancy_ : nullptr; }
  HeightMap* mutable_heights() { return heights_ ? &*heights_ : nullptr; }
  bool flat_obstacles() const { return flat_obstacles_; }

  Foothold foothold(const FootPose& foot, const RobotModel& robot) const;
  // Whether any cell a convex region (or segment) covers has H above `limit`, or the region
  // leaves a map. Exact, and cheap in open floor: it walks a max-pyramid of H and descends only
  // into blocks that are both too high and touched by the region.
  bool exceeds(std::span<const Vec2> region, double limit) const;

  // The clearance layer: per primary-grid cell, how far its centre is from the nearest cell centre
  // with H above the map's lowest H plus `above_floor` (capped at kClearanceCap). A planner sets
  // it to its robot's step-over height: every swing and legs test it makes has a limit at least
  // that high (the feet stand on cells no lower than the lowest), so where the layer shows open
  // floor around a region, the region cannot exceed the limit and the exact test is not needed.
  static constexpr double kClearanceCap = 0.6;  // [m]
  void set_clearance_threshold(double above_floor);
  // True only when nothing within `radius` of (x, y) has H above `limit` and the disk lies inside
  // the maps: then exceeds() is false for any region inside the disk. False says nothing.
  bool clear_within(double x, double y, double radius, double limit) const;
  // True only when the centre of a cell with H above the layer's threshold lies strictly within
  // `radius` of (x, y). False says nothing.
  bool high_within(double x, double y, double radius) const;

  // Per-cell facts on the primary grid (other maps sampled at the cell centre), precomputed.
  bool standable_cell(std::uint32_t i, std::uint32_t j) const {
    return standable_[primary_grid().index(i, j)] != 0;
  }
  double obstacle_height_cell(std::uint32_t i, std::uint32_t j) const {
    return obstacle_[primary_grid().index(i, j)];
  }

  // After editing the maps through mutable_*(): recompute the per-cell layers in a cell box of the
  // primary grid.
  void refresh(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1);

 private:
  bool compute_standable(std::uint32_t i, std::uint32_t j) const;
  double compute_obstacle_height(std::uint32_t i, std::uint32_t j) const;
  bool inside_all(std::span<const Vec2> region) const;
  bool standable_at(double x, double y) const;
  std::optional<OccupancyGrid> occupancy_;
  std::optional<HeightMap> heights_;
  bool flat_obstacles_ = false;
  void rebuild_pyramid();
  bool exceeds_block(const ConvexShape& region, double limit, std::size_t level, std::uint32_t bi,
                     std::uint32_t bj) const;
  // Recomputes the clearance layer in a cell box (grown by the cap); the whole grid when the
  // lowest H moved.
  void update_clearance(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1);
  double clearance_above_ = std::numeric_limits<double>::quiet_NaN();  // NaN: no layer
  double clearance_limit_ = std::numeric_limits<double>::infinity();   // lowest H + above
  double lowest_ = 0;                                                  // the lowest finite H
  std::vector<float> clearance_;                                       // [m] per cell
  std::vector<std::uint8_t> standable_;                                // per primary-grid cell
  // Per occupancy-grid cell one bit, set where it is not free (occupied or unknown), rows padded
  // to whole 64-bit words: the exact foothold test reads each row of cells a sole covers as one
  // or two words instead of cell by cell (near obstacles, a lab plan's footholds tried a
  // thousand such tests after each goal move).
  std::vector<std::uint64_t> blocked_bits_;
  std::size_t blocked_row_words_ = 0;
  void update_blocked_bits(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1);
  // Whether any of the cells i0 .. i1 of occupancy-grid row j is not free.
  bool any_blocked(std::uint32_t j, std::uint32_t i0, std::uint32_t i1) const;
  std::vector<float> obstacle_;  // H per primary-grid cell (+inf: unpassable)
  // Level k holds the max of H over blocks of 2^k x 2^k cells; level 0 is obstacle_ itself.
  struct Level {
    std::uint32_t width = 0, height = 0;
    std::vector<float> max;
  };
  std::vector<Level> pyramid_;
};

}  // namespace stepmap::planner
