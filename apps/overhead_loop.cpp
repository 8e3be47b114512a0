#include "stepmap/apps/overhead_loop.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "stepmap/apps/overhead.h"
#include "stepmap/apps/sim_loop.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/sim/experimenter.h"
#include "stepmap/sim/tracer.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kGoalStandoff = 0.24;  // from the ball's centre to the goal stance's midpoint [m]
constexpr double kGoalRoom = 0.04;      // free floor around each goal sole [m]

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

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

Result<loop::Percept> OverheadPerception::perceive(const loop::Tick& tick) {
  const std::uint32_t k = tick.k;
  const double now = tick.now;
  nlohmann::json& entry = *tick.entry;
  // What the robot really is now, and what its encoders say.
  auto t0 = Clock::now();
  const bool left_support = walk_.steps().back().left;
  auto legs = sim::leg_readings(walk_, now, seed_, left_support);
  if (!legs)
    return make_error("the robot's legs at step " + std::to_string(k) + ": " + legs.message());
  const std::array<LegAngles, 2>& encoders = legs->encoders;
  const auto body = robot_body_boxes(robot_, walk_.pelvis_at(now), legs->truth[0], legs->truth[1]);
  auto traced = sim::TracedScene::build(scene_, now, body);
  if (!traced) return traced.error();
  sim::ColourOptions colour_options;
  colour_options.seed = seed_;
  colour_options.frame = k;
  colour_ = sim::render_colour(*traced, rig_.rays, rig_.T_cam, colour_options);
  sim::DepthOptions depth_options;
  depth_options.seed = seed_;
  depth_options.frame = k;
  const DepthImage depth =
      sim::render_z_depth(*traced, rig_.depth_rays, rig_.T_depth, depth_options);
  // The stages' times for the charts (a refused frame has those it ran); the loop adds "plan".
  entry["stage_ms"]["render"] = ms_since(t0);
  t0 = Clock::now();

  // Sensing: the stance, the target and the obstacles.
  localize::StanceOptions stance_options;
  stance_options.correction = &rig_.correction;
  auto stance_estimate = localize::localize_stance(colour_, rig_.camera, robot_.chain, encoders,
                                                   left_support, stance_options);
  auto target = localize::locate_colour_object(colour_, rig_.camera, rig_.target_class, 0.05);
  entry["stage_ms"]["localize"] = ms_since(t0);
  loop::Percept p;
  if (!stance_estimate || !target) {
    p.refused = !stance_estimate ? stance_estimate.message() : target.message();
    spdlog::warn("step {}: frame refused: {}", k, p.refused);
    return p;
  }
  const localize::FootPoses& feet = stance_estimate->feet;
  const Pose true_left = walk_.foot_at(now, true), true_right = walk_.foot_at(now, false);
  const double foot_error_mm =
      500 * ((feet.left.translation() - true_left.translation()).head<2>().norm() +
             (feet.right.translation() - true_right.translation()).head<2>().norm());
  foot_errors_mm_.push_back(foot_error_mm);
  const std::vector<BodyBox> body_estimate = robot_body_boxes(
      robot_, stance_estimate->T_world_head * pelvis_to_head(robot_.chain).inverse(), encoders[0],
      encoders[1]);
  t0 = Clock::now();
  auto map = overhead_obstacle_map(depth, rig_.depth_calibration, rig_.grid, body_estimate, 0.03);
  entry["stage_ms"]["maps"] = ms_since(t0);
  if (!map) return make_error("step " + std::to_string(k) + ": obstacle map: " + map.message());
  map_ = std::move(*map);
  p.stance.support = left_support ? planner::Foot::Left : planner::Foot::Right;
  p.stance.left = foot_pose(feet.left);
  p.stance.right = foot_pose(feet.right);
  p.goal = upright_pose(target->floor.x(), target->floor.y(), 0.0, 0.0);
  p.occupancy = &map_;
  entry["stance_error_mm"] = foot_error_mm;
  entry["stance"] = {{"support", left_support ? "left" : "right"},
                     {"left", {p.stance.left.x, p.stance.left.y, p.stance.left.theta}},
                     {"right", {p.stance.right.x, p.stance.right.y, p.stance.right.theta}}};
  entry["target"] = {target->floor.x(), target->floor.y()};
  return p;
}

loop::GoalPolicy::Decision BallGoal::update(const loop::Tick& tick, const loop::Percept& percept,
                                            const OccupancyGrid& view,
                                            planner::FootstepPlanner& planner) {
  const Eigen::Vector2d target = percept.goal->translation().head<2>();
  const bool goal_blocked = target_ && !stance_clear(view, robot_, planner.goal(), kGoalRoom);
  if (target_ && !goal_blocked && (*target_ - target).norm() <= 0.03) return {true, false, {}};
  const planner::Stance& s = percept.stance;
  const Eigen::Vector2d mid(0.5 * (s.left.x + s.right.x), 0.5 * (s.left.y + s.right.y));
  const Eigen::Vector2d d = target - mid;
  const double toward = std::atan2(d.y(), d.x());
  for (int n = 0; n <= 12; ++n) {
    const double heading = toward + (n % 2 == 0 ? 1 : -1) * ((n + 1) / 2) * (kPi / 12);
    const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d g = target - kGoalStandoff * dir;
    const planner::Stance goal =
        planner::stance_at(g.x(), g.y(), heading, planner::Foot::Left, robot_.stance_width);
    if (!stance_clear(view, robot_, goal, kGoalRoom)) continue;
    if (!planner.set_goal(goal)) continue;
    target_ = target;
    (*tick.entry)["goal"] = {g.x(), g.y(), heading};
    return {true, true, {}};
  }
  spdlog::warn("step {}: no stance in front of the target has room", tick.k);
  return {target_.has_value(), false, "no stance in front of the target has room"};
}

OverheadObserver::OverheadObserver(sim::Scene& scene, const sim::ScriptedWalk& walk,
                                   const RobotModel& robot, const OverheadRig& rig,
                                   const OverheadPerception& perception, std::string out)
    : scene_(scene),
      walk_(walk),
      robot_(robot),
      rig_(rig),
      perception_(perception),
      out_(std::move(out)) {
  for (std::size_t i = 0; i < scene_.objects.size(); ++i)
    (scene_.objects[i].kind == sim::ObjectKind::kSphere ? ball_ : box_) = i;
}

void OverheadObserver::before_frame(const loop::Tick& tick) {
  if (tick.k == 10) {
    scene_.objects[ball_].x = 0.55;
    scene_.objects[ball_].y = -0.60;
    (*tick.entry)["event"] = "the ball moves to (0.55, -0.60)";
  }
  if (tick.k == 18 && tick.previous) {
    // On the plan, clear of the robot's feet and well before the goal.
    const auto at =
        sim::first_beyond(planned_landings(*tick.previous), feet_midpoint(walk_, tick.now), 0.35);
    if (at) {
      sim::put_down(scene_, box_, *at);
      (*tick.entry)["event"] = "the box is put onto the path at (" + std::to_string(at->x()) +
                               ", " + std::to_string(at->y()) + ")";
    }
  }
}

void OverheadObserver::no_plan(const loop::Tick& tick, const loop::Percept&,
                               const std::string& reason, const OccupancyGrid&, const HeightMap&,
                               bool) {
  spdlog::warn("step {}: no plan: {}", tick.k, reason);
}

void OverheadObserver::stepped(const loop::Tick& tick, const loop::Percept& percept,
                               const loop::Landing&, const planner::PlanResult& plan) {
  if (tick.k % 8 != 0) return;
  ImageRGB8 frame = perception_.last_image();
  for (const planner::Footstep& s : plan.steps)
    draw_sole(frame, rig_.camera, robot_, s.pose.x, s.pose.y, s.pose.theta, {240, 220, 40});
  for (const planner::FootPose* p : {&percept.stance.left, &percept.stance.right})
    draw_sole(frame, rig_.camera, robot_, p->x, p->y, p->theta, {40, 220, 60});
  char name[32];
  std::snprintf(name, sizeof name, "step_%03u.png", tick.k);
  if (auto w = write_png((fs::path(out_) / name).string(), frame); !w)
    spdlog::warn("{}", w.message());
}

}  // namespace stepmap::apps
