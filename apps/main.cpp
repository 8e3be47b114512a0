// stepmap: online environment reconstruction and footstep planning for biped robots.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "apps/demo_warp.h"
#include "apps/devices.h"
#include "apps/plan.h"

int main(int argc, char** argv) {
  CLI::App app{"stepmap: online floor mapping and footstep planning for biped robots"};
  app.require_subcommand(1);
  spdlog::set_pattern("stepmap: %^%l%$: %v");

  bool json = false;
  auto* devices =
      app.add_subcommand("devices", "List Vulkan devices and what the kernels use of them");
  devices->add_flag("--json", json, "Machine-readable output");

  stepmap::apps::WarpDemoOptions demo;
  auto* demo_cmd = app.add_subcommand(
      "demo", "Warp a walking camera's frames onto the lab floor and write the mosaic");
  demo_cmd->add_option("--out", demo.out_dir, "Output folder")->capture_default_str();
  demo_cmd->add_option("--backend", demo.backend, "vulkan or reference")->capture_default_str();
  demo_cmd->add_option("--device", demo.device,
                       "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  demo_cmd->add_option("--grid", demo.grid, "Floor grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  demo_cmd->add_option("--frames", demo.frames, "Frames along the walk")->capture_default_str();
  demo_cmd->add_flag("--validate", demo.validate, "Run with the Vulkan validation layer");

  stepmap::apps::PlanOptions plan;
  auto* plan_cmd =
      app.add_subcommand("plan", "Plan footsteps on an occupancy grid and/or a height map");
  plan_cmd->add_option("--map", plan.map, "Occupancy grid (map_server YAML)");
  plan_cmd->add_option("--height", plan.height, "Height map (YAML with a float TIFF layer)");
  plan_cmd->add_option("--start", plan.start, "Start stance x,y,theta[,left|right]")->required();
  plan_cmd->add_option("--goal", plan.goal, "Goal stance x,y,theta")->required();
  plan_cmd->add_option("--robot", plan.robot, "hrp2, nao or a robot YAML")->capture_default_str();
  plan_cmd->add_option("--deadline-ms", plan.deadline_ms,
                       "Planning deadline (default: one step cycle)");
  plan_cmd->add_option("--epsilon", plan.epsilon, "Heuristic weight (1 = optimal)")
      ->capture_default_str();
  plan_cmd->add_flag("--anytime", plan.anytime, "Lower epsilon to 1 while time remains");
  plan_cmd->add_flag("--flat-obstacles", plan.flat_obstacles,
                     "Occupied cells without heights are flat (may be stepped over, never on)");
  plan_cmd->add_option("--out", plan.out, "plan.json")->capture_default_str();
  plan_cmd->add_option("--png", plan.png, "Draw the plan on the map");

  CLI11_PARSE(app, argc, argv);
  if (plan_cmd->parsed()) return stepmap::apps::run_plan(plan);
  if (devices->parsed()) return stepmap::apps::run_devices(json);
  if (demo_cmd->parsed()) return stepmap::apps::run_warp_demo(demo);
  return 1;
}
