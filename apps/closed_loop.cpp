#include "apps/closed_loop.h"

#include <algorithm>
#include <numbers>

#include "sim/sensors.h"

namespace stepmap::apps {

planner::PlannerOptions closed_loop_planner_options(const RobotModel& robot, double epsilon) {
  planner::PlannerOptions options;
  options.epsilon = epsilon;
  options.deadline_s = robot.step_cycle_s;
  options.reuse_epsilon = std::max(options.reuse_epsilon, epsilon + 0.5);
  return options;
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
