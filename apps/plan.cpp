#include "stepmap/apps/plan.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <optional>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/plan_io.h"
#include "stepmap/planner/planner.h"

namespace stepmap::apps {

int run_plan(const PlanOptions& o) {
  if (o.map.empty() && o.height.empty()) {
    spdlog::error("plan: give --map (occupancy YAML), --height (height-map YAML), or both");
    return kExitUsage;
  }
  auto robot = load_robot(o.robot);
  if (!robot) {
    spdlog::error("{}", robot.message());
    return kExitUsage;
  }
  std::optional<OccupancyGrid> occupancy;
  std::optional<HeightMap> heights;
  if (!o.map.empty()) {
    auto m = read_occupancy_map(o.map);
    if (!m) {
      spdlog::error("{}", m.message());
      return kExitUsage;
    }
    occupancy = std::move(m.value());
  }
  if (!o.height.empty()) {
    auto m = read_height_map(o.height);
    if (!m) {
      spdlog::error("{}", m.message());
      return kExitUsage;
    }
    heights = std::move(m.value());
  }
  auto start = planner::parse_stance(o.start, robot->stance_width);
  auto goal = planner::parse_stance(o.goal, robot->stance_width);
  if (!start || !goal) {
    spdlog::error("{}", !start ? "--start: " + start.message() : "--goal: " + goal.message());
    return kExitUsage;
  }
  auto terrain =
      planner::Terrain::create(std::move(occupancy), std::move(heights), o.flat_obstacles);
  if (!terrain) {
    spdlog::error("{}", terrain.message());
    return kExitUsage;
  }
  planner::PlannerOptions options;
  options.epsilon = o.epsilon;
  options.anytime = o.anytime;
  options.free_space_heuristic = o.free_space_heuristic;
  options.heading_heuristic = o.heading_heuristic;
  options.deadline_s = (o.deadline_ms > 0 ? o.deadline_ms : robot->step_cycle_s * 1000) / 1000.0;
  auto p = planner::FootstepPlanner::create(*robot, std::move(terrain.value()), options);
  if (!p) {
    spdlog::error("{}", p.message());
    return kExitUsage;
  }
  if (Status s = p->set_goal(*goal); !s) {
    spdlog::error("{}", s.message());
    return kExitUsage;
  }
  const planner::PlanResult plan = p->plan(*start);
  if (Status s = planner::write_plan_json(o.out, plan, *robot); !s) {
    spdlog::error("{}", s.message());
    return kExitEnvironment;
  }
  if (!o.png.empty()) {
    if (Status s =
            write_png(o.png, planner::draw_plan(p->mutable_terrain(), *robot, plan, p->goal()));
        !s) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
  }
  std::printf(
      "plan: %s, %zu steps, cost %.3f, bound %.3f, %zu expansions, %.1f ms (heuristic %.1f ms)%s\n",
      planner::to_string(plan.status), plan.steps.size(), plan.cost, plan.bound, plan.expansions,
      plan.time_s * 1e3, p->heuristic_upkeep_s() * 1e3,
      plan.deadline_hit ? ", deadline reached" : "");
  if (plan.status != planner::PlanStatus::Found) {
    spdlog::warn("{}", plan.reason);
    return plan.status == planner::PlanStatus::Partial ? kExitOk : kExitNotMet;
  }
  return kExitOk;
}

}  // namespace stepmap::apps
