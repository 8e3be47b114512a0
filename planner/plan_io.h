#pragma once
// Plans to files: plan.json (`steps`: foot, x, y, theta, z; and cost, expansions, time, bound,
// status) and a PNG drawing of the plan on the map.
#include <string>

#include "base/result.h"
#include "core/image.h"
#include "core/robot_model.h"
#include "planner/planner.h"
#include "planner/terrain.h"

namespace stepmap::planner {

std::string plan_to_json(const PlanResult& plan, const RobotModel& robot);
Status write_plan_json(const std::string& path, const PlanResult& plan, const RobotModel& robot);

// The map (occupancy: white free, black occupied, grey unknown; heights: dark to bright) with the
// start, the goal and every footstep (left blue, right red), north up.
ImageRGB8 draw_plan(const Terrain& terrain, const RobotModel& robot, const PlanResult& plan,
                    const Stance& goal);

}  // namespace stepmap::planner
