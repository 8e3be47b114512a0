// `stepmap sim`: its options, and the command (a wrapper over sim::write_simulation).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/recorder.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// What can be refused is refused before the simulation starts (exit 2): the scene, the robot,
// the walk through the scene, the output folder. What fails after that is an I/O error (3).
int run_sim(const sim::SimulationOptions& o) {
  auto scene = sim::load_scene(o.scene);
  if (!scene) {
    spdlog::error("{}", scene.message());
    return kExitUsage;
  }
  auto robot = load_robot(o.robot.empty() ? (scene->overhead ? "nao" : "hrp2") : o.robot);
  if (!robot) {
    spdlog::error("{}", robot.message());
    return kExitUsage;
  }
  if (auto walk = sim::ScriptedWalk::plan(*scene, *robot, sim::walk_parameters_for(*robot));
      !walk) {
    spdlog::error("{}", walk.message());
    return kExitUsage;
  }
  // The recording is written into a folder of its own and moved into place when complete.
  auto folder = OutputFolder::create(o.out);
  if (!folder) {
    spdlog::error("{}", folder.message());
    return kExitUsage;
  }
  sim::SimulationOptions into = o;
  into.out = folder->path().string();
  auto summary = sim::write_simulation(into);
  Status moved = summary ? folder->commit() : summary.error();
  if (!moved) {
    spdlog::error("{}", moved.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s: %.2f s, %u camera, %u ToF, %u depth frames, %zu mocap frames\n",
              o.out.c_str(), summary->duration_s, summary->camera_frames, summary->tof_frames,
              summary->depth_frames, summary->mocap_frames);
  return kExitOk;
}

}  // namespace

void add_sim_commands(CLI::App& app, Commands& commands) {
  auto sim = std::make_shared<sim::SimulationOptions>();
  auto* sim_cmd = app.add_subcommand(
      "sim", "Simulate a walking robot's sensors and mocap; write a recording with truth");
  sim_cmd
      ->add_option("--scene", sim->scene,
                   "lab, lab-dynamic, lab-calibration, stairs, overhead, or a scene YAML")
      ->capture_default_str();
  sim_cmd->add_option("--robot", sim->robot,
                      "hrp2, nao or a robot YAML (default: nao for overhead, else hrp2)");
  sim_cmd->add_option("--frames", sim->frames, "Camera frames at 15 Hz (0: the whole walk)")
      ->capture_default_str()
      ->check(whole_number());
  // At most a day of simulated time.
  sim_cmd->add_option("--duration", sim->duration_s, "Seconds (instead of --frames)")
      ->check(finite_in(0, 86400));
  sim_cmd->add_option("--seed", sim->seed, "Noise seed: the same seed gives the same files")
      ->capture_default_str()
      ->check(whole_number());
  sim_cmd->add_option("--depth-size", sim->depth_size, "Depth camera: 640x480 or 1280x720")
      ->capture_default_str()
      ->check(CLI::IsMember(std::vector<std::string>{"640x480", "1280x720"}));
  sim_cmd->add_option("--out", sim->out, "Recording folder")->required();
  commands.add(sim_cmd, [sim] { return run_sim(*sim); });
}

}  // namespace stepmap::apps
