#pragma once
// The planner's heuristic: geodesic distance over the floor from the goal's two sole centres,
// on square cells of f x f primary-grid cells (16-connected: axis, diagonal and knight moves).
//
// The cells: f = 1 is the primary grid itself. A coarser field (the planner's default is about
// 2 cm: f = 2 on a 1 cm map) has f^2 times fewer cells to settle after every goal move, and its
// bounds are looser by the cell's size (a few cm on a path of metres). A coarse cell is a wall
// only where every primary-grid cell in it is one, so a path through the fine cells passes
// through coarse cells that are not walls, and the argument below holds with the coarse cell's
// size wherever it speaks of a cell.
//
// Admissible by construction. A plan's consecutive sole centres are at most R = max_step_reach
// apart, and the legs may not straddle an unpassable cell (planner validity), so every point on
// the polyline through the sole centres either lies within R/2 of a standable cell or over a cell
// a foot may pass over. Only cells that are neither standable nor passable, or farther than R/2
// from every standable cell, are walls here. So a cell the robot could step over or onto is never
// a wall, and ε = 1 stays optimal.
//
// Kept up to date instead of rebuilt: `update_cells` repairs the field after map changes (the
// cells whose shortest path ran through a changed cell are reset and re-propagated from their
// neighbours, and new openings propagate their shorter distances), and `move_goal` keeps the
// field valid for a moved goal by the triangle inequality, d(x, g') >= d(x, g) - |g - g'|,
// rebuilding only when the accumulated move exceeds `rebuild_after_m`.
//
// Settled lazily: a build or a goal move only seeds the Dijkstra, and `settle` /
// `settle_around` run it out to a radius (the planner: as far as a plan from its start may
// look). Its buckets are kept, so a later call goes on from where the last stopped. Below the
// frontier F (every cell nearer the goal than F is final) a cell's value is its distance, and
// beyond it F, a lower bound on the distance of any cell not yet reached: the field a search
// sees is min(d, F), which is admissible and, a minimum of two 1-Lipschitz functions, as
// consistent as d. The upkeep then grows with how far the robot is from the goal, not with the
// map's size.
#include <cstdint>
#include <vector>

#include "stepmap/core/robot_model.h"
#include "stepmap/planner/geometry.h"
#include "stepmap/planner/terrain.h"

namespace stepmap::planner {

class DistanceField {
 public:
  DistanceField() = default;
  // `factor`: the field's cell is factor x factor primary-grid cells (at least 1).
  void build(const Terrain& terrain, const RobotModel& robot, const std::vector<Vec2>& goals,
             std::uint32_t factor = 1);
  // After the terrain changed in cells [i0, i1] x [j0, j1] of the primary grid.
  void update_cells(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                    std::uint32_t j1);
  void move_goal(const std::vector<Vec2>& goals);
  // Runs the Dijkstra on until every cell nearer a goal than `radius` [m] is final (+inf: to the
  // end).
  void settle(double radius);
  // Settles (x, y) itself, then the field out to 1.5 times its distance plus 1 m: where a search
  // from there goes, detours behind it included. Unreachable: to the end (which proves it); off
  // the map: nothing (the bound is +inf there).
  void settle_around(double x, double y);
  // Every cell nearer a goal than this is final [m]; +inf once the field is complete.
  double frontier() const;

  // A lower bound on the floor distance a sole centre at (x, y) must still cover to reach a goal
  // sole centre [m]; +inf when no path exists.
  double lower_bound(double x, double y) const;
  bool reachable(double x, double y) const;
  // A point's value, min(d, F); +inf: no path; NaN: off the map.
  double value_at(double x, double y) const;
  // A lower bound on the floor distance between two sole centres from their values (value_at),
  // by the triangle inequality of the field's own metric: d(p, t) >= d(p, goal) - d(t, goal). It
  // sees walls where the straight line does not: around an obstacle between the two it grows.
  // +inf when p has no path to the goal while t has; 0 when either is off the map. A repair
  // bounds each state's separation from its fixed targets, so it looks each value up once.
  double separation_from_values(double da, double db) const;

  // The value, min(d, frontier) (+inf: no path), of the field cell holding the primary-grid cell
  // (i, j): what the bounds above build on.
  double cell_value(std::uint32_t i, std::uint32_t j) const {
    return value(static_cast<std::uint32_t>(grid_.index(i / factor_, j / factor_)));
  }
  // The field's cell size [m] (the primary grid's resolution times the factor).
  double resolution() const { return grid_.resolution; }
  // The most two cells' values can differ when a segment of `length` [m] that crosses no wall
  // joins a point of one to a point of the other (what separation_from_values() inverts): a
  // step's legs are such a segment, so values further apart than this prove no step joins them.
  double max_value_difference(double length) const;

  // Cells settled since the last build, goal move or map update (the upkeep's work).
  std::uint64_t cells_updated() const { return cells_updated_; }
  double goal_slack_m() const { return goal_slack_; }

 private:
  // Recomputes standability and walls around a changed box of primary-grid cells, then the
  // walls of the field cells over it; `flipped` collects the field cells whose wall flag changed.
  void compute_walls(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                     std::uint32_t j1, std::vector<std::uint32_t>* flipped);
  // Queues a tentative distance (cell c reached at d) for the Dijkstra.
  void push(double d, std::uint32_t c);
  void rebuild_distances();
  std::uint32_t cell_at(double x, double y) const;
  double value(std::uint32_t c) const;  // min(d, frontier): what lower_bound() builds on

  GridSpec fine_{};  // the terrain's primary grid
  GridSpec grid_{};  // the field's cells: fine_ coarsened by factor_ (the last row and column
                     // may reach past the map; points there are off the field)
  std::uint32_t factor_ = 1;
  double wall_radius_ = 0;               // R/2 [m]
  std::vector<std::uint8_t> standable_;  // per primary-grid cell
  std::vector<std::uint8_t> fine_wall_;  // per primary-grid cell
  std::vector<std::uint8_t> wall_;       // per field cell: all of its primary-grid cells walls
  std::vector<double> dist_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> sources_;
  // The Dijkstra's queue: bucket b holds cells reached at a distance in [b r, (b + 1) r), r the
  // cell size; buckets below next_bucket_ are done.
  std::vector<std::vector<std::pair<double, std::uint32_t>>> buckets_;
  std::size_t next_bucket_ = 0;
  std::vector<Vec2> goals_;
  double goal_slack_ = 0;
  double rebuild_after_m_ = 0.3;
  std::uint64_t cells_updated_ = 0;
};

}  // namespace stepmap::planner
