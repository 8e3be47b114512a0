#pragma once
// Plans to files: plan.json (`steps`: foot, x, y, theta, z; and cost, expansions, time, bound,
// status) and a PNG drawing of the plan on the map.
#include <string>

#include "stepmap/base/result.h"
#include "stepmap/core/image.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/planner.h"
#include "stepmap/planner/terrain.h"

namespace stepmap::planner {

// The layout of plan.json (docs/FORMATS.md), its `schema` field: raised when a field changes
// meaning or goes, not when one is added.
inline constexpr int kPlanJsonSchema = 1;
std::string plan_to_json(const PlanResult& plan, const RobotModel& robot);
Status write_plan_json(const std::string& path, const PlanResult& plan, const RobotModel& robot);

// The plan on the map picture of core/map_picture.h (the occupancy grid when the terrain has one,
// else the height map over its own range), with the start (green), the goal (magenta) and every
// footstep (left blue, right red) outlined, and all of them, free, occupied and unknown (or the
// colour bar) in its legend.
ImageRGB8 draw_plan(const Terrain& terrain, const RobotModel& robot, const PlanResult& plan,
                    const Stance& goal);

}  // namespace stepmap::planner
