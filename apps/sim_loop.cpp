#include "stepmap/apps/sim_loop.h"

#include <numbers>

#include "stepmap/sim/sensors.h"

namespace stepmap::apps {

Result<loop::Landing> SimStepper::take(const loop::Tick& tick, const planner::Footstep& next) {
  const std::uint64_t k = tick.k;
  loop::Landing s;
  s.left = next.foot == planner::Foot::Left;
  s.x = next.pose.x + sigma_xy_ * sim::hashed_gaussian(seed_, stream_, k);
  s.y = next.pose.y + sigma_xy_ * sim::hashed_gaussian(seed_, stream_ + 1, k);
  s.yaw = next.pose.theta + std::numbers::pi / 180 * sim::hashed_gaussian(seed_, stream_ + 2, k);
  walk_.add_step(s.left, s.x, s.y, s.yaw, tick.now);
  s.landed_at = walk_.last_landing();
  s.clearance_m = sim::sole_clearance(scene_, s.landed_at, s.x, s.y, s.yaw, robot_.foot_length,
                                      robot_.foot_width);
  return s;
}

Eigen::Vector2d feet_midpoint(const sim::ScriptedWalk& walk, double t) {
  return 0.5 *
         (walk.foot_at(t, true).translation() + walk.foot_at(t, false).translation()).head<2>();
}

std::vector<Eigen::Vector2d> planned_landings(const planner::PlanResult& plan) {
  std::vector<Eigen::Vector2d> p;
  for (const planner::Footstep& s : plan.steps) p.emplace_back(s.pose.x, s.pose.y);
  return p;
}

}  // namespace stepmap::apps
