#include "stepmap/apps/run_overhead.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/html_page.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/apps/overhead.h"
#include "stepmap/apps/overhead_loop.h"
#include "stepmap/apps/run_charts.h"
#include "stepmap/apps/sim_loop.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// The set-up, as on a real installation: the camera calibrated from boards, the compliance
// correction from a calibration session (other seeds), the depth camera registered to it.
Result<OverheadRig> set_up(const sim::Scene& scene, const RobotModel& robot,
                           const RunOverheadOptions& o) {
  OverheadRig rig;
  const CameraModel truth_camera = sim::overhead_camera_model();
  rig.T_cam = sim::overhead_camera_pose(*scene.overhead);
  rig.T_depth = sim::overhead_depth_pose(rig.T_cam);
  rig.rays = sim::make_camera_rays(truth_camera, 2);
  rig.depth_rays = sim::make_camera_rays(sim::depth_camera_model(), 1);
  auto camera = set_up_overhead_camera(truth_camera, rig.T_cam, o.true_calibration);
  if (!camera) return camera.error();
  rig.camera = *camera;
  rig.depth_calibration.camera = sim::depth_camera_model();
  rig.depth_calibration.T_world_cam = rig.T_depth;  // the Kinect's factory registration
  rig.depth_calibration.depth_scale = sim::DepthOptions{}.counts_per_metre;
  auto correction = calibrate_compliance(scene, robot, rig.camera, rig.rays, rig.T_cam,
                                         100000 + 100 * o.seed, 15);
  if (!correction) return make_error("compliance correction: " + correction.message());
  rig.correction = *correction;
  auto grid =
      grid_from_extent(-scene.area_x / 2, -scene.area_y / 2, scene.area_x, scene.area_y, 0.02);
  if (!grid) return grid.error();
  rig.grid = *grid;
  rig.target_class = localize::overhead_colour_classes()[0];
  return rig;
}

// index.html: run.json's figures, the charts along the run (or why they are missing; never a
// failure of the run) and the keyframes.
HtmlPage overhead_page(const std::string& folder, std::uint64_t seed, const loop::RunLog& log,
                       const nlohmann::json& report) {
  const loop::LoopTotals& t = log.totals;
  HtmlPage page;
  page.title = "stepmap run overhead, seed " + std::to_string(seed);
  page.summary = t.reached ? "Reached the ball." : "Stopped: " + t.stop_reason;
  page.figures = json_rows(report);
  const RunChartsDrawn charts = draw_run_charts(folder, log.entries, page.title);
  if (!charts.missing.empty()) {
    spdlog::warn("run overhead: {}", charts.missing);
    page.notes.push_back(charts.missing + ".");
  }
  page.images = charts.drawn;
  for (const std::string& name : pictures_in(folder, "step_"))
    page.images.push_back(
        {name, name + ": the overhead image, the plan's soles yellow, the feet green"});
  return page;
}

}  // namespace

int run_overhead(const RunOverheadOptions& o) {
  if (o.max_steps == 0 || !(o.epsilon >= 1)) {
    spdlog::error("--max-steps must be positive and --epsilon at least 1");
    return kExitUsage;
  }
  auto folder = OutputFolder::create(o.out);  // moved into place once run.json is written
  if (!folder) {
    spdlog::error("{}", folder.message());
    return kExitUsage;
  }
  auto loaded = sim::load_scene("overhead");
  auto robot = load_robot("nao");
  if (!loaded || !robot || !loaded->overhead) {
    spdlog::error("the embedded overhead scene or the nao preset is missing");
    return kExitEnvironment;
  }
  sim::Scene scene = *loaded;
  auto rig = set_up(scene, *robot, o);
  if (!rig) {
    spdlog::error("{}", rig.message());
    return kExitNotMet;
  }

  // The loop: obstacles grown by the margin (the map's cells are 2 cm, the localization and the
  // execution a few mm off, and a sole should not graze the box); unseen cells stay unknown; the
  // walk executes each planned step with 3 mm and 1 degree of error.
  sim::ScriptedWalk walk =
      sim::ScriptedWalk::standing(*robot, sim::walk_parameters_for(*robot), scene.robot_start_x,
                                  scene.robot_start_y, scene.robot_start_yaw);
  loop::LoopSettings settings;
  settings.max_steps = o.max_steps;
  settings.step_cycle_s = robot->step_cycle_s;
  settings.planner = loop::replanning_options(*robot, o.epsilon, o.expansions);
  settings.view.unknown_is_free = false;
  settings.view.margins = {o.margin};
  OverheadPerception perception(scene, walk, *robot, *rig, o.seed);
  BallGoal goal(*robot);
  SimStepper stepper(walk, scene, *robot, 0.003, o.seed, 31);
  OverheadObserver observer(scene, walk, *robot, *rig, perception, folder->path().string());
  auto log = loop::RunLog::open("");
  const auto wall0 = std::chrono::steady_clock::now();
  if (Status ran =
          loop::run_closed_loop(settings, *robot, perception, goal, stepper, observer, *log);
      !ran) {
    spdlog::error("{}", ran.message());  // a stage failed mid-run: no answer, no output
    return kExitEnvironment;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  const loop::LoopTotals& t = log->totals;
  double error_mean = 0, error_max = 0;
  for (double e : perception.foot_errors_mm()) {
    error_mean += e / static_cast<double>(perception.foot_errors_mm().size());
    error_max = std::max(error_max, e);
  }
  // How close the robot stopped to the ball (truth), for the report.
  Eigen::Vector2d ball_at = Eigen::Vector2d::Zero();
  for (const sim::SceneObject& object : scene.objects) {
    if (object.kind == sim::ObjectKind::kSphere) ball_at = {object.x, object.y};
  }
  const double ball_distance = (ball_at - feet_midpoint(walk, t.now)).norm();
  const double plan_ms_mean = t.replans ? 1000 * t.plan_time_s / t.replans : 0.0;
  nlohmann::json report{{"reached", t.reached},
                        {"stop_reason", t.reached ? "" : t.stop_reason},
                        {"steps", t.steps},
                        {"replans", t.replans},
                        {"replans_with_reuse", t.reused},
                        {"no_plan", t.no_plan},
                        {"partial_plans", t.partial},
                        {"goal_refusals", t.goal_refused},
                        {"frames_refused", t.refused},
                        {"deadline_overruns", t.overruns},
                        {"plan_time_ms_mean", plan_ms_mean},
                        {"plan_time_ms_max", 1000 * t.max_plan_time_s},
                        {"foot_error_mm_mean", error_mean},
                        {"foot_error_mm_max", error_max},
                        {"min_clearance_m", t.min_clearance},
                        {"collisions", t.collisions},
                        {"final_ball_distance_m", ball_distance},
                        {"wall_s", wall_s}};
  const HtmlPage page = overhead_page(folder->path().string(), o.seed, *log, report);
  Status written = log->write_json(folder->file("run.json"), report);
  if (written) written = write_html(folder->file("index.html"), page);
  if (written) written = folder->commit();
  if (!written) {
    spdlog::error("{}", written.message());
    return kExitEnvironment;
  }
  std::printf(
      "run overhead (seed %llu): %s after %zu steps, %zu replans (%zu reusing the "
      "previous plan), %zu deadline overruns; planning %.1f ms mean, %.1f ms max\n",
      static_cast<unsigned long long>(o.seed),
      t.reached ? "reached the ball" : ("stopped: " + t.stop_reason).c_str(), t.steps, t.replans,
      t.reused, t.overruns, plan_ms_mean, 1000 * t.max_plan_time_s);
  std::printf(
      "localized feet: %.2f mm mean, %.2f mm max error; closest sole to an obstacle "
      "%.1f mm, %zu collisions; stopped %.3f m from the ball; %.1f s; %s/run.json\n",
      error_mean, error_max, 1000 * t.min_clearance, t.collisions, ball_distance, wall_s,
      o.out.c_str());
  return t.reached && t.collisions == 0 ? kExitOk : kExitNotMet;
}

}  // namespace stepmap::apps
