#include "apps/run_overhead.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "apps/closed_loop.h"
#include "apps/overhead.h"
#include "core/image_io.h"
#include "core/robot_body.h"
#include "localize/overhead.h"
#include "planner/planner.h"
#include "sim/sensors.h"
#include "sim/tracer.h"
#include "sim/walk.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

planner::FootPose foot_pose(const Pose& p) {
  return {p.translation().x(), p.translation().y(), yaw_of(p)};
}

// The sole's rectangle corners on the floor.
std::array<Eigen::Vector2d, 4> sole_corners(const RobotModel& robot, double x, double y,
                                            double yaw) {
  const Eigen::Rotation2Dd R(yaw);
  const double a = robot.foot_length / 2, b = robot.foot_width / 2;
  std::array<Eigen::Vector2d, 4> c{Eigen::Vector2d(a, b), Eigen::Vector2d(-a, b),
                                   Eigen::Vector2d(-a, -b), Eigen::Vector2d(a, -b)};
  for (auto& p : c) p = Eigen::Vector2d(x, y) + R * p;
  return c;
}

void draw_line(ImageRGB8& image, Eigen::Vector2d a, Eigen::Vector2d b,
               std::array<std::uint8_t, 3> colour) {
  const int n = static_cast<int>(std::ceil((b - a).lpNorm<Eigen::Infinity>())) + 1;
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
    const long u = std::lround(p.x()), v = std::lround(p.y());
    if (u < 0 || v < 0 || u >= image.width || v >= image.height) continue;
    std::copy_n(colour.data(), 3,
                image.at(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v)));
  }
}

Eigen::Vector2d to_pixel(const localize::OverheadCamera& c, const Eigen::Vector2d& floor) {
  const Eigen::Vector3d p = c.T_world_cam.inverse() * Eigen::Vector3d(floor.x(), floor.y(), 0);
  double xd = 0, yd = 0;
  distort_normalized(c.camera.distortion, p.x() / p.z(), p.y() / p.z(), xd, yd);
  return {c.camera.fx * xd + c.camera.cx, c.camera.fy * yd + c.camera.cy};
}

void draw_sole(ImageRGB8& image, const localize::OverheadCamera& camera, const RobotModel& robot,
               double x, double y, double yaw, std::array<std::uint8_t, 3> colour) {
  const auto c = sole_corners(robot, x, y, yaw);
  for (std::size_t k = 0; k < 4; ++k)
    draw_line(image, to_pixel(camera, c[k]), to_pixel(camera, c[(k + 1) % 4]), colour);
}

constexpr double kGoalStandoff = 0.24;  // from the ball's centre to the goal stance's midpoint [m]
constexpr double kGoalRoom = 0.04;      // free floor around each goal sole [m]

// Whether both soles of a stance, grown by `room`, lie on free cells of the map.
bool stance_clear(const OccupancyGrid& map, const RobotModel& robot, const planner::Stance& s,
                  double room) {
  const GridSpec& g = map.grid;
  for (const planner::FootPose* f : {&s.left, &s.right}) {
    const double a = robot.foot_length / 2 + room, b = robot.foot_width / 2 + room;
    const Eigen::Rotation2Dd R(f->theta);
    for (double u = -a; u <= a + 1e-9; u += g.resolution / 2) {
      for (double v = -b; v <= b + 1e-9; v += g.resolution / 2) {
        const Eigen::Vector2d p = Eigen::Vector2d(f->x, f->y) + R * Eigen::Vector2d(u, v);
        const double ci = std::floor((p.x() - g.x0) / g.resolution);
        const double cj = std::floor((p.y() - g.y0) / g.resolution);
        if (ci < 0 || cj < 0 || ci >= g.width || cj >= g.height) return false;
        if (map.cells[g.index(static_cast<std::uint32_t>(ci), static_cast<std::uint32_t>(cj))] !=
            kOccFree)
          return false;
      }
    }
  }
  return true;
}

}  // namespace

int run_overhead(const RunOverheadOptions& o) {
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !std::ofstream(fs::path(o.out) / "run.json")) {
    spdlog::error("{}: cannot write the output folder", o.out);
    return 1;
  }
  if (o.max_steps == 0 || !(o.epsilon >= 1)) {
    spdlog::error("--max-steps must be positive and --epsilon at least 1");
    return 1;
  }
  auto loaded = sim::load_scene("overhead");
  auto robot = load_robot("nao");
  if (!loaded || !robot || !loaded->overhead) {
    spdlog::error("the embedded overhead scene or the nao preset is missing");
    return 1;
  }
  sim::Scene scene = *loaded;
  std::size_t ball = 0, box = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    (scene.objects[i].kind == sim::ObjectKind::kSphere ? ball : box) = i;

  // The set-up, as on a real installation: the camera calibrated from boards, the compliance
  // correction from a calibration session (other seeds), the depth camera registered to it.
  const CameraModel truth_camera = sim::overhead_camera_model();
  const Pose T_cam = sim::overhead_camera_pose(*scene.overhead);
  const Pose T_depth = sim::overhead_depth_pose(T_cam);
  const sim::CameraRays rays = sim::make_camera_rays(truth_camera, 2);
  const sim::CameraRays depth_rays = sim::make_camera_rays(sim::depth_camera_model(), 1);
  auto set_up = set_up_overhead_camera(truth_camera, T_cam, o.true_calibration);
  if (!set_up) {
    spdlog::error("{}", set_up.message());
    return 1;
  }
  const localize::OverheadCamera camera = *set_up;
  CameraCalibration depth_calibration;
  depth_calibration.camera = sim::depth_camera_model();
  depth_calibration.T_world_cam = T_depth;  // the Kinect's factory registration to its colour
  depth_calibration.depth_scale = sim::DepthOptions{}.counts_per_metre;
  auto correction =
      calibrate_compliance(scene, *robot, camera, rays, T_cam, 100000 + 100 * o.seed, 15);
  if (!correction) {
    spdlog::error("compliance correction: {}", correction.message());
    return 1;
  }
  auto grid =
      grid_from_extent(-scene.area_x / 2, -scene.area_y / 2, scene.area_x, scene.area_y, 0.02);
  if (!grid) {
    spdlog::error("{}", grid.message());
    return 1;
  }
  const ColourClass target_class = localize::overhead_colour_classes()[0];

  sim::ScriptedWalk walk =
      sim::ScriptedWalk::standing(*robot, sim::walk_parameters_for(*robot), scene.robot_start_x,
                                  scene.robot_start_y, scene.robot_start_yaw);
  planner::PlannerOptions planner_options = closed_loop_planner_options(*robot, o.epsilon);
  if (o.expansions > 0) {
    planner_options.max_expansions = o.expansions;
    planner_options.deadline_s = std::numeric_limits<double>::infinity();
  }
  std::optional<planner::FootstepPlanner> footstep_planner;
  std::optional<planner::PlanResult> previous;
  std::optional<Eigen::Vector2d> goal_target;  // the target position the goal was made for

  struct Summary {
    std::size_t steps = 0, replans = 0, reused = 0, no_plan = 0, refused = 0, overruns = 0;
    std::size_t collisions = 0;
    double min_clearance = std::numeric_limits<double>::infinity();
    double plan_time_s = 0, max_plan_time_s = 0;
    std::vector<double> foot_errors_mm;
  } summary;
  nlohmann::json log = nlohmann::json::array();
  double now = 0;
  bool reached = false;
  std::string stop_reason;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint32_t k = 0; k <= o.max_steps; ++k) {
    nlohmann::json entry{{"k", k}, {"t", now}};
    // The experimenter (paper 001, Fig. 13): moves the ball away, then puts the box onto the
    // robot's current path.
    if (k == 10) {
      scene.objects[ball].x = 0.55;
      scene.objects[ball].y = -0.60;
      entry["event"] = "the ball moves to (0.55, -0.60)";
    }
    if (k == 18 && previous) {
      // On the plan, 0.35 m ahead of the robot (clear of its feet, well before the goal).
      const Eigen::Vector2d here =
          0.5 * (walk.foot_at(now, true).translation() + walk.foot_at(now, false).translation())
                    .head<2>();
      for (const planner::Footstep& s : previous->steps) {
        const Eigen::Vector2d p(s.pose.x, s.pose.y);
        if ((p - here).norm() < 0.35) continue;
        scene.objects[box].x = p.x();
        scene.objects[box].y = p.y();
        entry["event"] = "the box is put onto the path at (" + std::to_string(p.x()) + ", " +
                         std::to_string(p.y()) + ")";
        break;
      }
    }
    // What the robot really is now, and what its encoders say.
    const bool left_support = walk.steps().back().left;
    auto legs = sim::leg_readings(walk, now, o.seed, left_support);
    if (!legs) {
      spdlog::error("the robot's legs at step {}: {}", k, legs.message());
      return 1;
    }
    const std::array<LegAngles, 2>& encoders = legs->encoders;
    const auto body = robot_body_boxes(*robot, walk.pelvis_at(now), legs->truth[0], legs->truth[1]);
    auto traced = sim::TracedScene::build(scene, now, body);
    if (!traced) {
      spdlog::error("{}", traced.message());
      return 1;
    }
    sim::ColourOptions colour_options;
    colour_options.seed = o.seed;
    colour_options.frame = k;
    ImageRGB8 colour = sim::render_colour(*traced, rays, T_cam, colour_options);
    sim::DepthOptions depth_options;
    depth_options.seed = o.seed;
    depth_options.frame = k;
    const DepthImage depth = sim::render_z_depth(*traced, depth_rays, T_depth, depth_options);

    // Sensing: the stance, the target and the obstacles.
    localize::StanceOptions stance_options;
    stance_options.correction = &*correction;
    auto stance_estimate = localize::localize_stance(colour, camera, robot->chain, encoders,
                                                     left_support, stance_options);
    auto target = localize::locate_colour_object(colour, camera, target_class, 0.05);
    if (!stance_estimate || !target) {
      const std::string why = !stance_estimate ? stance_estimate.message() : target.message();
      spdlog::warn("step {}: frame refused: {}", k, why);
      entry["refused"] = why;
      ++summary.refused;
      log.push_back(entry);
      now += robot->step_cycle_s;  // stand still for a cycle and look again
      continue;
    }
    const localize::FootPoses& feet = stance_estimate->feet;
    const Pose true_left = walk.foot_at(now, true), true_right = walk.foot_at(now, false);
    const double foot_error_mm =
        500 * ((feet.left.translation() - true_left.translation()).head<2>().norm() +
               (feet.right.translation() - true_right.translation()).head<2>().norm());
    summary.foot_errors_mm.push_back(foot_error_mm);
    const std::vector<BodyBox> body_estimate = robot_body_boxes(
        *robot, stance_estimate->T_world_head * pelvis_to_head(robot->chain).inverse(), encoders[0],
        encoders[1]);
    auto map = overhead_obstacle_map(depth, depth_calibration, *grid, body_estimate, 0.03);
    if (!map) {
      spdlog::error("step {}: obstacle map: {}", k, map.message());
      return 1;
    }
    // A safety margin around what the map says is occupied: the map's cells are 2 cm, the
    // localization and the execution a few mm off, and a sole should not graze the box.
    inflate_occupied(*map, o.margin);
    planner::Stance stance;
    stance.support = left_support ? planner::Foot::Left : planner::Foot::Right;
    stance.left = foot_pose(feet.left);
    stance.right = foot_pose(feet.right);
    stand_on_soles(*robot, planner_options, {stance.left, stance.right}, {0.0, 0.0}, *map, nullptr);
    entry["stance_error_mm"] = foot_error_mm;
    entry["stance"] = {{"support", left_support ? "left" : "right"},
                       {"left", {stance.left.x, stance.left.y, stance.left.theta}},
                       {"right", {stance.right.x, stance.right.y, stance.right.theta}}};
    entry["target"] = {target->floor.x(), target->floor.y()};

    // The map into the planner: built once, then edited where it changed.
    if (!footstep_planner) {
      auto terrain = planner::Terrain::create(*map, std::nullopt);
      if (!terrain) {
        spdlog::error("{}", terrain.message());
        return 1;
      }
      auto created = planner::FootstepPlanner::create(*robot, std::move(*terrain), planner_options);
      if (!created) {
        spdlog::error("{}", created.message());
        return 1;
      }
      footstep_planner.emplace(std::move(*created));
    } else if (auto updated = footstep_planner->update_maps(&*map, nullptr); !updated) {
      spdlog::error("{}", updated.message());
      return 1;
    }
    // The goal: standing in front of the ball, facing it, with room around the feet; redone when
    // the ball moves or an obstacle comes too near it. Approaches from the robot's side first,
    // then turning away from it in 15 degree steps.
    const bool goal_blocked =
        goal_target && !stance_clear(*map, *robot, footstep_planner->goal(), kGoalRoom);
    if (!goal_target || goal_blocked || (*goal_target - target->floor).norm() > 0.03) {
      const Eigen::Vector2d mid(0.5 * (stance.left.x + stance.right.x),
                                0.5 * (stance.left.y + stance.right.y));
      const Eigen::Vector2d d = target->floor - mid;
      const double toward = std::atan2(d.y(), d.x());
      bool set = false;
      for (int n = 0; n <= 12 && !set; ++n) {
        const double heading = toward + (n % 2 == 0 ? 1 : -1) * ((n + 1) / 2) * (kPi / 12);
        const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
        const Eigen::Vector2d g = target->floor - kGoalStandoff * dir;
        const planner::Stance goal =
            planner::stance_at(g.x(), g.y(), heading, planner::Foot::Left, robot->stance_width);
        if (!stance_clear(*map, *robot, goal, kGoalRoom)) continue;
        if (!footstep_planner->set_goal(goal)) continue;
        set = true;
        goal_target = target->floor;
        previous.reset();  // a new goal: the old plan leads elsewhere
        entry["goal"] = {g.x(), g.y(), heading};
      }
      if (!set) {
        spdlog::warn("step {}: no stance in front of the target has room", k);
        entry["goal_refused"] = "no stance in front of the target has room";
      }
    }
    if (goal_target && footstep_planner->at_goal(stance)) {
      reached = true;
      entry["at_goal"] = true;
      log.push_back(entry);
      break;
    }
    if (k == o.max_steps) {
      stop_reason = "the step limit (" + std::to_string(o.max_steps) + ") was reached";
      log.push_back(entry);
      break;
    }
    planner::PlanResult plan =
        previous ? footstep_planner->replan(stance, *previous) : footstep_planner->plan(stance);
    ++summary.replans;
    summary.reused += plan.reused_steps > 0 ? 1 : 0;
    summary.overruns += plan.time_s > planner_options.deadline_s + 0.001 ? 1 : 0;
    summary.plan_time_s += plan.time_s;
    summary.max_plan_time_s = std::max(summary.max_plan_time_s, plan.time_s);
    entry["plan"] = plan_summary_json(plan);
    if (plan.status == planner::PlanStatus::Found && plan.steps.empty()) {
      // The planner's own goal test, on the lattice, says the robot stands at the goal.
      reached = true;
      entry["at_goal"] = true;
      log.push_back(entry);
      break;
    }
    if (plan.steps.empty()) {
      spdlog::warn("step {}: no plan: {}", k, plan.reason);
      ++summary.no_plan;
      previous.reset();
      log.push_back(entry);
      now += robot->step_cycle_s;
      if (summary.no_plan > 10) {
        stop_reason = "no plan for ten cycles: " + plan.reason;
        break;
      }
      continue;
    }
    // Execute the first step, as well as the robot can (3 mm, 1 degree).
    const TakenStep taken =
        take_step(walk, scene, *robot, plan.steps[0], now, 0.003, o.seed, 31, k);
    now = taken.landed_at;
    ++summary.steps;
    summary.min_clearance = std::min(summary.min_clearance, taken.clearance_m);
    summary.collisions += taken.clearance_m <= 0 ? 1 : 0;
    entry["step"] = {{"foot", taken.left ? "left" : "right"},
                     {"x", taken.x},
                     {"y", taken.y},
                     {"theta", taken.yaw},
                     {"clearance_m", taken.clearance_m}};
    log.push_back(entry);
    previous = std::move(plan);
    // Keyframes: the overhead image with the plan (yellow) and the feet as localized (green).
    if (k % 8 == 0) {
      ImageRGB8 frame = colour;
      for (const planner::Footstep& s : previous->steps)
        draw_sole(frame, camera, *robot, s.pose.x, s.pose.y, s.pose.theta, {240, 220, 40});
      for (const Pose* f : {&feet.left, &feet.right}) {
        const planner::FootPose p = foot_pose(*f);
        draw_sole(frame, camera, *robot, p.x, p.y, p.theta, {40, 220, 60});
      }
      char name[32];
      std::snprintf(name, sizeof name, "step_%03u.png", k);
      if (auto w = write_png((fs::path(o.out) / name).string(), frame); !w)
        spdlog::warn("{}", w.message());
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  double error_mean = 0, error_max = 0;
  for (double e : summary.foot_errors_mm) {
    error_mean += e / static_cast<double>(summary.foot_errors_mm.size());
    error_max = std::max(error_max, e);
  }
  // How close the robot stopped to the ball (truth), for the report.
  const Eigen::Vector2d ball_at(scene.objects[ball].x, scene.objects[ball].y);
  const Eigen::Vector2d mid =
      0.5 *
      (walk.foot_at(now, true).translation() + walk.foot_at(now, false).translation()).head<2>();
  const double ball_distance = (ball_at - mid).norm();
  nlohmann::json report{
      {"reached", reached},
      {"stop_reason", reached ? "" : stop_reason},
      {"steps", summary.steps},
      {"replans", summary.replans},
      {"replans_with_reuse", summary.reused},
      {"no_plan", summary.no_plan},
      {"frames_refused", summary.refused},
      {"deadline_overruns", summary.overruns},
      {"plan_time_ms_mean", summary.replans ? 1000 * summary.plan_time_s / summary.replans : 0.0},
      {"plan_time_ms_max", 1000 * summary.max_plan_time_s},
      {"foot_error_mm_mean", error_mean},
      {"foot_error_mm_max", error_max},
      {"min_clearance_m", summary.min_clearance},
      {"collisions", summary.collisions},
      {"final_ball_distance_m", ball_distance},
      {"wall_s", wall_s},
      {"log", log}};
  std::ofstream(fs::path(o.out) / "run.json") << report.dump(2) << "\n";
  std::printf(
      "run overhead (seed %llu): %s after %zu steps, %zu replans (%zu reusing the "
      "previous plan), %zu deadline overruns; planning %.1f ms mean, %.1f ms max\n",
      static_cast<unsigned long long>(o.seed),
      reached ? "reached the ball" : ("stopped: " + stop_reason).c_str(), summary.steps,
      summary.replans, summary.reused, summary.overruns,
      summary.replans ? 1000 * summary.plan_time_s / summary.replans : 0.0,
      1000 * summary.max_plan_time_s);
  std::printf(
      "localized feet: %.2f mm mean, %.2f mm max error; closest sole to an obstacle "
      "%.1f mm, %zu collisions; stopped %.3f m from the ball; %.1f s; %s/run.json\n",
      error_mean, error_max, 1000 * summary.min_clearance, summary.collisions, ball_distance,
      wall_s, o.out.c_str());
  return reached && summary.collisions == 0 ? 0 : 2;
}

}  // namespace stepmap::apps
