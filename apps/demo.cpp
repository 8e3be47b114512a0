#include "stepmap/apps/demo.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "stepmap/apps/demo_report.h"
#include "stepmap/apps/demo_world.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/apps/sim_loop.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

namespace fs = std::filesystem;

int run_demo(const DemoOptions& o) {
  // Everything that can be refused, before any work.
  auto loaded = sim::load_scene(o.scene);
  if (!loaded) {
    spdlog::error("demo: {}", loaded.message());
    return kExitUsage;
  }
  sim::Scene scene = *loaded;
  auto robot = load_robot(o.robot);
  if (!robot) {
    spdlog::error("demo: {}", robot.message());
    return kExitUsage;
  }
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("demo: --grid: {}", grid.message());
    return kExitUsage;
  }
  if (!scene.goal) {
    spdlog::error("demo: scene '{}' has no goal", scene.name);
    return kExitUsage;
  }
  if (o.range_sensor != "tof" && o.range_sensor != "depth") {
    spdlog::error("demo: --range-sensor {}: not a range sensor (tof or depth)", o.range_sensor);
    return kExitUsage;
  }
  if (o.backend != "vulkan" && o.backend != "reference") {
    spdlog::error("demo: --backend {}: not a backend (vulkan or reference)", o.backend);
    return kExitUsage;
  }
  if (o.steps == 0 || !(o.epsilon >= 1)) {
    spdlog::error("demo: --steps must be positive and --epsilon at least 1");
    return kExitUsage;
  }
  for (const sim::SceneObject& object : scene.objects) {
    if (sim::footprint_distance(object, 0.0, Eigen::Vector2d(scene.goal->x, scene.goal->y)) <
        robot->foot_length / 2) {
      spdlog::error("demo: the goal ({:.2f}, {:.2f}) lies on obstacle '{}'", scene.goal->x,
                    scene.goal->y, object.name);
      return kExitUsage;
    }
  }
  // Everything goes into a folder of its own, moved into place once the run has its answer.
  auto folder = OutputFolder::create(o.out);
  std::error_code ec;
  if (folder && o.keep_frames > 0) fs::create_directories(folder->path() / "frames", ec);
  if (!folder || ec) {
    spdlog::error("demo: {}", folder ? o.out + ": cannot create frames/" : folder.message());
    return kExitUsage;
  }
  const std::string out = folder->path().string();

  // The robot's sensors, and the maps: both paths on the device in one submit per frame, or
  // their scalar references.
  const DemoRig rig = make_demo_rig(*robot, o.range_sensor == "tof", o.seed);
  auto classes = learn_classes(scene, rig.camera_rays);
  if (!classes) {
    spdlog::error("demo: {}", classes.message());
    return kExitUsage;
  }
  auto map_settings = demo_map_settings(rig, *grid, std::move(*classes));
  if (map_settings) {
    if (auto checked = mapping::checked_settings(*map_settings); !checked)
      map_settings = checked.error();
  }
  if (!map_settings) {
    spdlog::error("demo: {}", map_settings.message());
    return kExitUsage;
  }
  map_settings->device = o.device;
  map_settings->validate = o.validate;
  // Settings checked, what is left to fail is the device.
  auto maps = mapping::create_map_builder(o.backend, *map_settings);
  if (!maps) {
    spdlog::error("demo: {}", maps.message());
    return kExitEnvironment;
  }
  mapping::MapBuilder& map_builder = **maps;

  // The loop: the walk executes each planned step with 5 mm and 1 degree of error.
  sim::ScriptedWalk walk =
      sim::ScriptedWalk::standing(*robot, sim::walk_parameters_for(*robot), scene.robot_start_x,
                                  scene.robot_start_y, scene.robot_start_yaw);
  const loop::LoopSettings settings = demo_loop_settings(*robot, o.steps, o.epsilon, o.expansions);
  DemoPerception perception(scene, walk, *robot, rig, map_builder,
                            DemoSensing{o.seed, o.video, o.keep_frames, out});
  MocapGoal goal(*robot);
  SimStepper stepper(walk, scene, *robot, 0.005, o.seed, 51);
  auto log = loop::RunLog::open(folder->file("footsteps.csv"));
  if (!log) {
    spdlog::error("demo: {}", log.message());
    return kExitUsage;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  std::uint32_t video_frames = 0;
  {
    // The progress bar is a diagnostic: not with --quiet.
    const bool progress = !o.quiet && spdlog::should_log(spdlog::level::info);
    DemoObserver observer(scene, walk, *robot, perception,
                          DemoObserver::Settings{o.steps, o.video, progress, out});
    if (Status ran =
            loop::run_closed_loop(settings, *robot, perception, goal, stepper, observer, *log);
        !ran) {
      // A sensor, the device or the stepper failed mid-run: no answer, and no output.
      spdlog::error("demo: {}", ran.message());
      return kExitEnvironment;
    }
    video_frames = observer.video_frames();
  }

  // The final maps: the camera's occupancy and the last frame's median-filtered height map, and
  // their accuracy against the truth over what the sensors saw in the last frame (the
  // simulator's own visibility, not the maps' last-seen layers: elsewhere a moved obstacle's old
  // place keeps what was last seen of it, as it should until it is seen again).
  const mapping::MapOutputs& final_maps = map_builder.outputs();
  Status written = write_final_maps(folder->path().string(), final_maps, *log, *robot);
  DemoRun run{scene.name,
              robot->name,
              out,
              o.seed,
              map_builder.label(),
              map_builder.traffic(),
              settings.planner.deadline_s,
              perception.times(),
              perception.stance_error_mm_sum(),
              summarize_scores(perception.final_scores()),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
              video_frames};
  if (written) written = write_demo_report(run, *log, o.quiet);
  const bool run_reached = log->totals.reached && log->totals.collisions == 0;
  if (!written) {
    spdlog::error("demo: {}", written.message());
    return kExitEnvironment;
  }
  if (Status moved = folder->commit(); !moved) {
    spdlog::error("demo: {}", moved.message());
    return kExitEnvironment;
  }
  if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  if (o.validate && map_builder.validation_errors() > 0) {
    spdlog::error("demo: {} validation errors", map_builder.validation_errors());
    return kExitNotMet;
  }
  return run_reached ? kExitOk : kExitNotMet;
}

}  // namespace stepmap::apps
