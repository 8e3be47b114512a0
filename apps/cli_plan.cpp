// `stepmap plan`: its options.
#include <memory>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/plan.h"

namespace stepmap::apps {

void add_plan_commands(CLI::App& app, Commands& commands) {
  auto plan = std::make_shared<PlanOptions>();
  auto* plan_cmd =
      app.add_subcommand("plan", "Plan footsteps on an occupancy grid and/or a height map");
  plan_cmd->add_option("--map", plan->map, "Occupancy grid (map_server YAML)");
  plan_cmd->add_option("--height", plan->height, "Height map (YAML with a float TIFF layer)");
  plan_cmd->add_option("--start", plan->start, "Start stance x,y,theta[,left|right]")->required();
  plan_cmd->add_option("--goal", plan->goal, "Goal stance x,y,theta")->required();
  plan_cmd->add_option("--robot", plan->robot, "hrp2, nao or a robot YAML")->capture_default_str();
  // 0 (the default) is the robot's step cycle; at most a day.
  plan_cmd
      ->add_option("--deadline-ms", plan->deadline_ms,
                   "Planning deadline (default: one step cycle)")
      ->check(finite_in(0, 86'400'000));
  plan_cmd->add_option("--epsilon", plan->epsilon, "Heuristic weight (1 = optimal)")
      ->capture_default_str()
      ->check(finite_in(1, 1e6));
  plan_cmd->add_flag("--anytime", plan->anytime, "Lower epsilon to 1 while time remains");
  plan_cmd->add_flag("--free-space-heuristic", plan->free_space_heuristic,
                     "Add the free-space cost table to the heuristic (exact on an empty floor: the "
                     "bound holds; built in ~2 s at the default lattice)");
  plan_cmd->add_flag("--heading-heuristic", plan->heading_heuristic,
                     "Add the heading field to the heuristic (counts the turns that walls force; "
                     "a proven bound; seeded per goal, tens of ms on a 4 m room)");
  plan_cmd->add_flag("--flat-obstacles", plan->flat_obstacles,
                     "Occupied cells without heights are flat (may be stepped over, never on)");
  plan_cmd->add_option("--out", plan->out, "plan.json")->capture_default_str();
  plan_cmd->add_option("--png", plan->png, "Draw the plan on the map, with a legend");
  commands.add(plan_cmd, [plan] { return run_plan(*plan); });
}

}  // namespace stepmap::apps
