#pragma once
// What a footstep planner is asked and what it answers: its options and a plan's result.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "stepmap/planner/footstep.h"
#include "stepmap/planner/growth_budget.h"

namespace stepmap::planner {

struct PlannerOptions {
  double lattice_xy = 0.01;         // [m]
  std::uint32_t heading_bins = 72;  // 5 degrees
  double epsilon = 1.0;             // weighted A*: f = g + epsilon h; 1 = optimal
  bool anytime = false;             // lower epsilon by epsilon_step to 1 while time remains
  double epsilon_step = 0.5;
  double deadline_s = std::numeric_limits<double>::infinity();  // per plan()/replan() call
  // A budget of expansions per plan()/replan() call (0: none), met like the deadline: the best
  // partial plan. Unlike a wall-clock deadline it gives the same plans on any machine and under
  // any load (sanitizers, a busy CI), which is what reproducible closed-loop tests need.
  std::size_t max_expansions = 0;
  std::size_t max_states = 4'000'000;  // memory bound (~100 bytes a state)
  // The distance field's cell (distance_field.h): the whole number of the map's cells nearest to
  // this, at least one; 0: the lattice's spacing, which is as fine as a plan places a foot (the
  // map's cell with the heading field, whose wall test coarse cells weaken). Its
  // upkeep after a goal move falls with the square of the cell, and its bounds loosen by the
  // cell's size. A wall thinner than two of its cells may be stepped over by the field's knight
  // moves: it still bounds the cost from below, but no longer proves a goal behind it unreachable.
  double field_cell = 0;                // [m]
  double goal_tolerance_xy = 0.05;      // the last sole centre before the closing step, [m]
  double goal_tolerance_theta = 0.175;  // each foot, [rad] (10 degrees)
  double step_cost = 1.0;               // every step
  double turn_cost = 0.2;               // per radian of the step's turn
  double side_cost = 1.0;               // per metre off the nominal stance width
  double reuse_epsilon = 1.5;  // a still-valid previous plan is kept when within this of optimal
  // Weighted A* (epsilon > 1) ends as soon as its cheapest plan found is proven within epsilon of
  // optimal (its cost over the lower bound of the reported bound), instead of once no state has a
  // smaller g + epsilon h; a repair ends at its first plan. false: the classic termination.
  bool stop_once_proven = true;
  // When an obstacle blocks the previous plan: the expansions a repair may spend stepping around
  // it back onto the plan's still-valid tail before the full search runs (0: no repair). The
  // repair's heuristic is the distance-field one. Off by default: since weighted A* stops once
  // its plan is proven within epsilon, the seeded search is as fast as a plan from scratch and
  // the repair slower (docs/PERFORMANCE.md, "the early stop").
  std::size_t repair_expansions = 0;
  // Search states: false = the foot placed last (each node keeps the concrete stance it was
  // reached with, so every swing is still checked from where the swing foot really stood); true =
  // the whole stance (last foot and other foot), exact but with about the library size more
  // states. epsilon = 1 is optimal over the state space chosen.
  bool stance_states = false;
  // Adds the free-space cost table (planner/free_space_cost.h) to the heuristic, for goals of the
  // robot's nominal stance: it knows the turns and side steps that reaching the goal takes, which
  // the distance field cannot. It is the exact cost on an empty floor, so it is a proven lower
  // bound and the bounds stay proven; for that, the lattice is laid in the goal stance's frame
  // (not the map's) whenever the table is in use. Built when the planner is made, over the map's
  // extent from any goal, as far as `free_space_max_cells` cells (2 bytes each) allow; beyond
  // that the distance terms alone guide the search.
  bool free_space_heuristic = false;
  std::size_t free_space_max_cells = 8'000'000;
  // Adds the heading field (planner/heading_field.h) to the heuristic: the cost to the goal over a
  // relaxation of the lattice into square blocks of about `heading_cell` metres (a whole number
  // of lattice cells, at least one) and the lattice's heading bins, which counts the turns that
  // walls force and that neither the distance field nor the table sees. A proven lower bound, so
  // the bounds stay proven. Seeded again after every goal or map change and settled lazily, as far
  // as the plan looks: that is upkeep. Where blocks x 2 x bins would exceed `heading_max_states`,
  // the blocks grow until they fit.
  bool heading_heuristic = false;
  double heading_cell = 0.04;                  // [m]
  std::size_t heading_max_states = 1'000'000;  // 8 MB of distances
};

// Seconds on a monotonic clock; tests inject their own.
Clock steady_clock_seconds();

enum class PlanStatus { Found, Partial, NoPlan };
const char* to_string(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::NoPlan;
  std::string reason;           // why there is no (complete) plan
  Stance start;                 // the start stance on the lattice
  std::vector<Footstep> steps;  // after the start stance
  double cost = 0;
  double bound = std::numeric_limits<double>::infinity();  // cost <= bound * optimal cost
  std::size_t expansions = 0;
  std::size_t states = 0;
  double time_s = 0;
  bool deadline_hit = false;
  bool reused = false;           // the previous plan was kept (replan)
  std::size_t reused_steps = 0;  // steps of the previous plan still valid and kept or seeded
};

}  // namespace stepmap::planner
