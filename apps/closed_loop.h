#pragma once
// What the two closed loops in simulation (`stepmap demo`, `stepmap run overhead`) share: the
// planner's options for replanning at every stance change, a plan's summary for the run log,
// and the robot taking the next step as well as it can.
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/height_map.h"
#include "core/occupancy_grid.h"
#include "core/robot_model.h"
#include "planner/planner.h"
#include "sim/scene.h"
#include "sim/walk.h"

namespace stepmap::apps {

// Deadline one step cycle; a kept plan was found at epsilon, so searching for a better one only
// pays when it is worse than that (reuse_epsilon at least epsilon + 0.5).
planner::PlannerOptions closed_loop_planner_options(const RobotModel& robot, double epsilon);

// Where the robot stands is floor it stands on, whatever the maps say there now (something moved
// next to it, or a sensor last saw a leg there): the cells under each sole become free, and with
// a height map, the sole's height (from the legs). Otherwise the planner refuses the very stance
// the robot is in, and the robot stops for good. Both the soles as measured and as the planner
// snaps them to its lattice (`options`) are freed.
void stand_on_soles(const RobotModel& robot, const planner::PlannerOptions& options,
                    const std::array<planner::FootPose, 2>& soles,
                    const std::array<double, 2>& sole_z, OccupancyGrid& occupancy,
                    HeightMap* heights);

// status, steps, cost, bound, expansions, time_ms, reused_steps.
nlohmann::json plan_summary_json(const planner::PlanResult& plan);

struct TakenStep {
  bool left = true;
  double x = 0, y = 0, yaw = 0;  // where the sole landed
  double landed_at = 0;          // [s] on the walk's clock
  double clearance_m = 0;        // to the nearest object's true footprint (<= 0: on it)
};

// The swing foot lands on `next` off by Gaussian errors (sigma_xy metres, 1 degree; streams
// `stream`..`stream + 2` of `seed`, index `k`), one step cycle after `now`, and is scored against
// the scene's true objects at the landing.
TakenStep take_step(sim::ScriptedWalk& walk, const sim::Scene& scene, const RobotModel& robot,
                    const planner::Footstep& next, double now, double sigma_xy, std::uint64_t seed,
                    std::uint64_t stream, std::uint64_t k);

}  // namespace stepmap::apps
