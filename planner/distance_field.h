#pragma once
// The planner's heuristic: geodesic distance over the floor from the goal's two sole centres,
// on the terrain's primary grid (16-connected: axis, diagonal and knight moves).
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
#include <cstdint>
#include <vector>

#include "core/robot_model.h"
#include "planner/geometry.h"
#include "planner/terrain.h"

namespace stepmap::planner {

class DistanceField {
 public:
  DistanceField() = default;
  void build(const Terrain& terrain, const RobotModel& robot, const std::vector<Vec2>& goals);
  // After the terrain changed in cells [i0, i1] x [j0, j1] of the primary grid.
  void update_cells(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                    std::uint32_t j1);
  void move_goal(const std::vector<Vec2>& goals);

  // A lower bound on the floor distance a sole centre at (x, y) must still cover to reach a goal
  // sole centre [m]; +inf when no path exists.
  double lower_bound(double x, double y) const;
  bool reachable(double x, double y) const;
  // A lower bound on the floor distance between two sole centres, (x, y) and (tx, ty), by the
  // triangle inequality of the field's own metric: d(p, t) >= d(p, goal) - d(t, goal). It sees
  // walls where the straight line does not: around an obstacle between the two it grows. +inf
  // when (x, y) has no path to the goal while (tx, ty) has.
  double separation_lower_bound(double x, double y, double tx, double ty) const;

  std::uint64_t cells_updated() const { return cells_updated_; }  // work of the last upkeep
  double goal_slack_m() const { return goal_slack_; }

 private:
  // Recomputes standability and walls around a changed box; `flipped` collects the cells whose
  // wall flag changed.
  void compute_walls(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                     std::uint32_t j1, std::vector<std::uint32_t>* flipped);
  void propagate(std::vector<std::pair<double, std::uint32_t>>& heap);
  void rebuild_distances();
  std::uint32_t cell_at(double x, double y) const;

  GridSpec grid_{};
  double wall_radius_ = 0;  // R/2 [m]
  std::vector<std::uint8_t> standable_;
  std::vector<std::uint8_t> wall_;
  std::vector<double> dist_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> sources_;
  std::vector<Vec2> goals_;
  double goal_slack_ = 0;
  double rebuild_after_m_ = 0.3;
  std::uint64_t cells_updated_ = 0;
};

}  // namespace stepmap::planner
