#pragma once
#include <string>

namespace stepmap::apps {

struct PlanOptions {
  std::string map, height, start, goal, robot = "hrp2", out = "plan.json", png;
  double deadline_ms = 0;  // 0: the robot's step cycle
  double epsilon = 1.0;
  bool anytime = false;
  bool free_space_heuristic = false;
  bool heading_heuristic = false;
  bool flat_obstacles = false;
};

// `stepmap plan`: a footstep plan from --start to --goal on an occupancy grid and/or height map.
int run_plan(const PlanOptions& options);

}  // namespace stepmap::apps
