// `stepmap devices`, `stepmap demo` and `stepmap warp-demo`: their options.
#include <memory>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/demo.h"
#include "stepmap/apps/demo_warp.h"
#include "stepmap/apps/devices.h"

namespace stepmap::apps {

void add_demo_commands(CLI::App& app, Commands& commands) {
  auto json = std::make_shared<bool>(false);
  auto* devices =
      app.add_subcommand("devices", "List Vulkan devices and what the kernels use of them");
  devices->add_flag("--json", *json, "Machine-readable output");
  commands.add(devices, [json] { return run_devices(*json); });

  auto demo = std::make_shared<DemoOptions>();
  auto* demo_cmd = app.add_subcommand(
      "demo",
      "The main job, paper 000's closed loop: the HRP-2 walks to a moving goal through a room "
      "whose obstacles move, mapping on Vulkan and replanning at every step");
  demo_cmd->add_option("--scene", demo->scene, "Embedded scene or scene YAML")
      ->capture_default_str();
  demo_cmd->add_option("--robot", demo->robot, "hrp2, nao or a robot YAML")->capture_default_str();
  demo_cmd->add_option("--seed", demo->seed, "Noise seed")
      ->capture_default_str()
      ->check(whole_number());
  demo_cmd->add_option("--steps", demo->steps, "At most this many steps")
      ->capture_default_str()
      ->check(whole_number(1));
  demo_cmd->add_option("--grid", demo->grid, "Map grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  demo_cmd->add_option("--epsilon", demo->epsilon, "Planner heuristic weight")
      ->capture_default_str()
      ->check(finite_in(1, 1e6));
  demo_cmd->add_option("--device", demo->device,
                       "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  demo_cmd
      ->add_option("--backend", demo->backend,
                   "vulkan (both paths on the device) or reference (their scalar oracles)")
      ->capture_default_str();
  demo_cmd
      ->add_option("--range-sensor", demo->range_sensor,
                   "depth (Kinect-like Z-depth) or tof (SwissRanger-like, offset mask "
                   "calibrated on a wall at set-up)")
      ->capture_default_str();
  demo_cmd->add_flag("--validate", demo->validate, "Run with the Vulkan validation layer");
  demo_cmd
      ->add_option("--expansions", demo->expansions,
                   "Plan with this many expansions per replan instead of the step cycle's "
                   "deadline (reproducible runs)")
      ->check(whole_number());
  demo_cmd->add_flag("!--no-video", demo->video, "Keyframes only, no MP4");
  demo_cmd
      ->add_option("--keep-frames", demo->keep_frames,
                   "Write the maps of the first N frames to OUT/frames/ (to compare backends)")
      ->check(whole_number());
  demo_cmd->add_option("--out", demo->out, "Output folder")->capture_default_str();
  commands.add(demo_cmd, [demo] { return run_demo(*demo); });

  auto warp = std::make_shared<WarpDemoOptions>();
  auto* warp_cmd = app.add_subcommand(
      "warp-demo", "Warp a walking camera's frames onto the lab floor and write the mosaic");
  warp_cmd->add_option("--out", warp->out_dir, "Output folder")->capture_default_str();
  warp_cmd->add_option("--backend", warp->backend, "vulkan or reference")->capture_default_str();
  warp_cmd->add_option("--device", warp->device,
                       "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  warp_cmd->add_option("--grid", warp->grid, "Floor grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  warp_cmd->add_option("--frames", warp->frames, "Frames along the walk")
      ->capture_default_str()
      ->check(whole_number(1));
  warp_cmd->add_flag("--validate", warp->validate, "Run with the Vulkan validation layer");
  commands.add(warp_cmd, [warp] { return run_warp_demo(*warp); });
}

}  // namespace stepmap::apps
