#pragma once
// The simulator's side of the closed loop (loop/closed_loop.h): the walk that executes each
// footstep, as well as the robot can, scored against the scene's true objects.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "stepmap/core/robot_model.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

// The swing foot lands on the planned footstep off by Gaussian errors (sigma_xy metres, 1 degree;
// streams `stream`..`stream + 2` of `seed`, index the tick's k), one step cycle after the tick.
class SimStepper final : public loop::Stepper {
 public:
  SimStepper(sim::ScriptedWalk& walk, const sim::Scene& scene, const RobotModel& robot,
             double sigma_xy, std::uint64_t seed, std::uint64_t stream)
      : walk_(walk),
        scene_(scene),
        robot_(robot),
        sigma_xy_(sigma_xy),
        seed_(seed),
        stream_(stream) {}
  Result<loop::Landing> take(const loop::Tick& tick, const planner::Footstep& next) override;

 private:
  sim::ScriptedWalk& walk_;
  const sim::Scene& scene_;
  const RobotModel& robot_;
  double sigma_xy_;
  std::uint64_t seed_, stream_;
};

// The midpoint of the robot's true soles at `t`.
Eigen::Vector2d feet_midpoint(const sim::ScriptedWalk& walk, double t);

// The landings of a plan, in order.
std::vector<Eigen::Vector2d> planned_landings(const planner::PlanResult& plan);

}  // namespace stepmap::apps
