#pragma once
// The closed loop of both papers: at every stance change, perceive (where the robot stands, the
// maps, the goal), make the planner's view of the maps, keep the goal, replan from the plan being
// followed, and take its first step. The world comes in through three interfaces, so the same loop
// runs in the simulator and on a robot: Perception (sensors, localization, maps), GoalPolicy
// (where to stand at the end) and Stepper (what executes a footstep: the simulated walk, or a
// robot's controller). A LoopObserver sees each stage (an experimenter who edits the world, the
// pictures). The loop reads no truth and knows no simulator.
#include <array>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/loop/planner_view.h"
#include "stepmap/loop/run_log.h"
#include "stepmap/planner/planner.h"

namespace stepmap::loop {

// Deadline one step cycle; a kept plan was found at epsilon, so searching for a better one only
// pays when it is worse than that (reuse_epsilon at least epsilon + 0.5). `expansions` > 0 plans
// to that budget of expansions instead of the deadline, the same on any machine.
planner::PlannerOptions replanning_options(const RobotModel& robot, double epsilon,
                                           std::size_t expansions = 0);

// One stance change, as each part of the loop sees it.
struct Tick {
  std::uint32_t k = 0;                            // the stance change, from 0
  double now = 0;                                 // [s] on the robot's clock
  const planner::PlanResult* previous = nullptr;  // the plan being followed, if any
  nlohmann::json* entry = nullptr;                // this stance change's log entry
};

// What perception knows at one stance change. The maps are borrowed until the next perceive().
struct Percept {
  // Not empty: the frame was refused (the robot stands a cycle and looks again).
  std::string refused;
  planner::Stance stance;                    // as localized
  std::array<double, 2> sole_z{0, 0};        // the soles' heights, left and right [m]
  std::optional<Pose> goal;                  // the goal's marker or target, as perceived
  const OccupancyGrid* occupancy = nullptr;  // the maps the planner's view is made from
  const HeightMap* heights = nullptr;        // null: no height map
};

class Perception {
 public:
  virtual ~Perception() = default;
  // An error stops the loop (a sensor or the device failed); a frame it cannot use is a Percept
  // with `refused` set.
  virtual Result<Percept> perceive(const Tick& tick) = 0;
};

class GoalPolicy {
 public:
  virtual ~GoalPolicy() = default;
  struct Decision {
    bool have_goal = false;  // the planner has a goal to plan to
    bool drop_plan = false;  // a new goal that the plan being followed does not lead to
    std::string refused;     // not empty: why the perceived goal could not be planned to
  };
  // Sets the planner's goal when the perceived goal calls for a new one; `view` is the planner's
  // view of the maps this frame.
  virtual Decision update(const Tick& tick, const Percept& percept, const OccupancyGrid& view,
                          planner::FootstepPlanner& planner) = 0;
};

class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual Result<Landing> take(const Tick& tick, const planner::Footstep& next) = 0;
};

class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void before_frame(const Tick&) {}  // before perceiving: the world may change
  // After the frame's decision: the plan (empty at the goal or at the step limit) and whether
  // the robot stands at the goal.
  virtual void decided(const Tick&, const Percept&, const planner::FootstepPlanner&,
                       const std::vector<planner::Footstep>& /*plan*/, bool /*at_goal*/) {}
  // No plan from this stance even on the smallest margin (`reason`, the planner's), and the
  // view the planner refused; `first`: the run's first cycle without a plan.
  virtual void no_plan(const Tick&, const Percept&, const std::string& /*reason*/,
                       const OccupancyGrid& /*view_occupancy*/, const HeightMap& /*view_heights*/,
                       bool /*first*/) {}
  // After a step: the tick's clock is the landing's, its plan the one stepped on, and it has no
  // log entry (the step's is written).
  virtual void stepped(const Tick&, const Percept&, const Landing&,
                       const planner::PlanResult& /*plan*/) {}
};

struct LoopSettings {
  std::uint32_t max_steps = 60;    // the loop stops at this stance change
  std::uint32_t max_no_plan = 10;  // it stops after more stance changes without a plan
  double step_cycle_s = 0.8;       // how long the robot stands when it does not step [s]
  planner::PlannerOptions planner;
  PlannerViewSettings view;
};

// Runs the loop from tick 0 to the goal, the step limit or too many cycles without a plan;
// everything it decides goes into `log`. An error is a failure of one of the interfaces or of the
// planner's set-up, after which `log` holds the cycles before it.
Status run_closed_loop(const LoopSettings& settings, const RobotModel& robot,
                       Perception& perception, GoalPolicy& goal, Stepper& stepper,
                       LoopObserver& observer, RunLog& log);

}  // namespace stepmap::loop
