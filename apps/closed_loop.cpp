#include "apps/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "planner/geometry.h"
#include "sim/sensors.h"

namespace stepmap::apps {

planner::PlannerOptions closed_loop_planner_options(const RobotModel& robot, double epsilon) {
  planner::PlannerOptions options;
  options.epsilon = epsilon;
  options.deadline_s = robot.step_cycle_s;
  // The turns and side steps near a goal cost the distance heuristic whole plateaus of
  // expansions; the free-space table knows them, and is a proven lower bound.
  options.free_space_heuristic = true;
  // A lattice as fine as the robot needs and no finer: the heading bin is the largest that holds
  // every turn of the library exactly (15 degrees for HRP-2's 15 and 30 degree turns, 20 for
  // NAO's), and a long-stepping robot gets 2 cm cells (the maps' own; its steps are 10-30 cm).
  // Each halving of a lattice axis is a halving of the states a search must fill before a
  // detour around a new obstacle shows.
  long gcd_tenths = 0;
  for (const StepDelta& s : robot.steps) {
    gcd_tenths = std::gcd(gcd_tenths, std::lround(std::abs(s.dtheta) * 1800 / std::numbers::pi));
  }
  if (gcd_tenths > 0 && 3600 % gcd_tenths == 0 && 3600 / gcd_tenths >= 12)
    options.heading_bins = static_cast<std::uint32_t>(3600 / gcd_tenths);
  options.lattice_xy = max_step_reach(robot) > 0.2 ? 0.02 : 0.01;
  // The distance field on cells of two lattice spacings: after a goal move its settling falls
  // with the square of the cell, while the free-space table carries the heuristic in the open.
  // A wall thinner than two such cells no longer proves a goal behind it unreachable
  // (distance_field.h): the search then proves it by running out of stances. The figures behind
  // this are in docs/PERFORMANCE.md.
  options.field_cell = 2 * options.lattice_xy;
  options.reuse_epsilon = std::max(options.reuse_epsilon, epsilon + 0.5);
  // The detour repair is off (as by default): the loop meets its deadline without it, and its
  // plans hug the old plan, which led the robot along boxes into pockets that the noisy height
  // map then closed (docs/PERFORMANCE.md has the runs).
  options.repair_expansions = 0;
  return options;
}

void stand_on_soles(const RobotModel& robot, const planner::PlannerOptions& options,
                    const std::array<planner::FootPose, 2>& measured,
                    const std::array<double, 2>& measured_z, OccupancyGrid& occupancy,
                    HeightMap* heights) {
  const GridSpec& g = occupancy.grid;
  const double q = options.lattice_xy, bin = 2 * std::numbers::pi / options.heading_bins;
  std::array<planner::FootPose, 4> soles;
  std::array<double, 4> sole_z;
  for (std::size_t f = 0; f < 2; ++f) {
    soles[f] = measured[f];
    soles[f + 2] = {std::round(measured[f].x / q) * q, std::round(measured[f].y / q) * q,
                    std::round(measured[f].theta / bin) * bin};
    sole_z[f] = sole_z[f + 2] = measured_z[f];
  }
  // Exactly the cells the planner's foothold test covers (a sliver counts).
  for (std::size_t f = 0; f < soles.size(); ++f) {
    const auto corners = planner::foot_corners(soles[f], robot.foot_length, robot.foot_width);
    const std::vector<planner::Vec2> sole(corners.begin(), corners.end());
    planner::for_each_covered_cell(g, sole, [&](std::uint32_t i, std::uint32_t j) {
      const std::size_t cell = g.index(i, j);
      occupancy.cells[cell] = kOccFree;
      if (heights && cell < heights->height.size())
        heights->height[cell] = static_cast<float>(sole_z[f]);
      return true;
    });
  }
}

nlohmann::json plan_summary_json(const planner::PlanResult& plan) {
  return {{"status", planner::to_string(plan.status)},
          {"steps", plan.steps.size()},
          {"cost", plan.cost},
          {"bound", plan.bound},
          {"expansions", plan.expansions},
          {"time_ms", 1000 * plan.time_s},
          {"reused_steps", plan.reused_steps}};
}

TakenStep take_step(sim::ScriptedWalk& walk, const sim::Scene& scene, const RobotModel& robot,
                    const planner::Footstep& next, double now, double sigma_xy, std::uint64_t seed,
                    std::uint64_t stream, std::uint64_t k) {
  TakenStep s;
  s.left = next.foot == planner::Foot::Left;
  s.x = next.pose.x + sigma_xy * sim::hashed_gaussian(seed, stream, k);
  s.y = next.pose.y + sigma_xy * sim::hashed_gaussian(seed, stream + 1, k);
  s.yaw = next.pose.theta + std::numbers::pi / 180 * sim::hashed_gaussian(seed, stream + 2, k);
  walk.add_step(s.left, s.x, s.y, s.yaw, now);
  s.landed_at = walk.last_landing();
  s.clearance_m =
      sim::sole_clearance(scene, s.landed_at, s.x, s.y, s.yaw, robot.foot_length, robot.foot_width);
  return s;
}

}  // namespace stepmap::apps
