#pragma once
// The cost to reach the goal on an empty floor, as a table over where the last-placed foot stands
// relative to the goal stance: the planner's second heuristic term, for the turns and the side
// steps that the distance field cannot see (it knows how far a sole is from the goal, not which
// way the robot faces). Near the goal that is most of the cost: a robot beside its goal and facing
// away must turn before it can walk there, and with distance alone the search floods the plateau
// of turning steps (a 9-step plan took 22 000 expansions at epsilon 3).
//
// Built once per robot by a backward Dijkstra over the step library, with the goal stance at the
// origin: its left sole at (0, +w/2), its right at (0, -w/2), both heading along x (w the robot's
// stance width). A right foot placed last is looked up mirrored (y -> -y, theta -> -theta), since
// the library is the mirror image for right support. Cells of `cell` metres and the planner's
// heading bins: each backward step rounds to the nearest cell, so the table is an estimate of the
// lattice's own free-space cost, not a proven lower bound; the planner reports no suboptimality
// bound when it uses it.
#include <cstdint>
#include <vector>

#include "core/robot_model.h"
#include "planner/footstep.h"

namespace stepmap::planner {

struct StepCosts {
  double step_cost = 1.0, turn_cost = 0.2, side_cost = 1.0;
  double goal_tolerance_xy = 0.05, goal_tolerance_theta = 0.175;
};

class FreeSpaceCost {
 public:
  FreeSpaceCost() = default;
  static FreeSpaceCost build(const RobotModel& robot, const StepCosts& costs,
                             std::uint32_t heading_bins, double cell = 0.025, double range = 2.0);

  bool empty() const { return cost_.empty(); }
  // The cost still to pay when the foot on `side` was placed last at `foot`, given in the goal
  // stance's frame. Beyond `reliable_range()` of the goal the pose is moved in along the line to
  // the goal, keeping its heading, and the distance left over is added at the robot's best speed
  // (the library's longest two-step advance): continuous at the edge, so that the search is not
  // drawn to where the table ends. +inf for a pose the table never reached.
  double at(Foot side, const FootPose& foot_in_goal) const;

  double cell() const { return cell_; }
  double range() const { return range_; }
  double stance_width() const { return stance_width_; }
  double reliable_range() const { return range_ - 0.3; }
  std::size_t reached_cells() const { return reached_; }

 private:
  double lookup(Foot side, double x, double y, double theta) const;
  double cell_ = 0, range_ = 0, stance_width_ = 0;
  double cost_per_metre_ = 0;                     // beyond the reliable range
  std::uint32_t half_ = 0, side_ = 0, bins_ = 0;  // cells from the centre, per side, headings
  std::vector<float> cost_;                       // [bin][j][i], left foot placed last
  std::size_t reached_ = 0;
};

}  // namespace stepmap::planner
