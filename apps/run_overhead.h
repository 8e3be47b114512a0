#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace stepmap::apps {

struct RunOverheadOptions {
  std::uint64_t seed = 1;
  std::uint32_t max_steps = 120;
  double epsilon = 2.0;           // the planner's heuristic weight
  double margin = 0.03;           // obstacles grown by this for the planner [m]
  bool true_calibration = false;  // skip Zhang + floor pose; use the simulator's camera
  // > 0: plan with this budget of expansions per replan instead of the wall-clock deadline, so
  // that a run is the same on any machine.
  std::size_t expansions = 0;
  std::string out = "stepmap-overhead";
};

// `stepmap run overhead`: paper 001's Fig. 13 in simulation. The NAO walks under the ceiling
// camera toward the red ball; at every footstep-gesture transition it is localized from the
// overhead image and its encoders, the ball is found in the colour image and the obstacle map is
// built from the depth image, and the planner replans from the localized stance (reusing the
// previous plan) toward a stance in front of the ball. The robot executes the first step with a
// small error. An experimenter moves the ball, then puts the box onto the robot's path. Nothing
// in the loop reads the simulator's truth; the report scores against it.
int run_overhead(const RunOverheadOptions& options);

}  // namespace stepmap::apps
