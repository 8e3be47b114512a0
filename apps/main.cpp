// stepmap: online environment reconstruction and footstep planning for biped robots.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "apps/demo_warp.h"
#include "apps/devices.h"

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

  CLI11_PARSE(app, argc, argv);
  if (devices->parsed()) return stepmap::apps::run_devices(json);
  if (demo_cmd->parsed()) return stepmap::apps::run_warp_demo(demo);
  return 1;
}
