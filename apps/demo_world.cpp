#include "stepmap/apps/demo_world.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <unistd.h>

#include "stepmap/apps/sim_loop.h"
#include "stepmap/calib/tof_offsets.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/sim/experimenter.h"
#include "stepmap/sim/mocap_sim.h"
#include "stepmap/sim/tracer.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
// How close to a sole an experimenter brings a crossing obstacle before holding it still.
constexpr double kHoldDistance = 0.30;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A mocap body's pose as the system measures it: its markers with 0.5 mm of noise, fitted.
Result<Pose> mocap_fit(const MocapBody& body, const Pose& T_world_body, std::uint64_t seed,
                       std::uint64_t stream, std::uint64_t frame) {
  std::vector<Eigen::Vector3d> seen;
  for (std::size_t m = 0; m < body.markers_in_body.size(); ++m) {
    const std::uint64_t k = 3 * (frame * 16 + m);
    seen.push_back(T_world_body * body.markers_in_body[m] +
                   0.0005 * Eigen::Vector3d(sim::hashed_gaussian(seed, stream, k),
                                            sim::hashed_gaussian(seed, stream, k + 1),
                                            sim::hashed_gaussian(seed, stream, k + 2)));
  }
  auto fit = localize::fit_rigid_body(body.markers_in_body, seen, body.marker_labels);
  if (!fit) return fit.error();
  return fit->T_world_body;
}

// The ToF's offset mask from 50 frames of the simulator's wall 1.5 m in front of the sensor.
Result<std::vector<float>> calibrate_tof_offsets(const CameraModel& tof,
                                                 const sim::TofOptions& sensor) {
  auto traced = sim::TracedScene::build(sim::tof_wall_scene(1.5), 0);
  if (!traced) return traced.error();
  const sim::CameraRays rays = sim::make_camera_rays(tof, 2);
  Pose T = Pose::Identity();  // 1 m up, looking along +x: the wall is the plane z = 1.5
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.0);
  std::vector<DepthImage> frames;
  for (std::uint64_t k = 0; k < 50; ++k) {
    sim::TofOptions options = sensor;
    options.seed = 1000003;  // the calibration session's own noise
    options.frame = k;
    frames.push_back(sim::render_tof(*traced, rays, T, options).range);
  }
  auto mask = calib::estimate_tof_offsets(frames, tof, Eigen::Vector3d::UnitZ(), 1.5);
  if (!mask) return mask.error();
  for (float& v : *mask) {
    if (!std::isfinite(v)) v = 0;  // a pixel the wall session could not measure: uncorrected
  }
  return mask;
}

}  // namespace

loop::LoopSettings demo_loop_settings(const RobotModel& robot, std::uint32_t max_steps,
                                      double epsilon, std::size_t expansions) {
  // Camera obstacles grow by this for the planner: the map's cells, the stance's error, and the
  // room a moving obstacle covers while the foot swings. When it boxes the robot in (an obstacle
  // seen late, or set down next to the robot), the robot steps out on a half and a quarter of it.
  constexpr double kObstacleMargin = 0.12;
  loop::LoopSettings settings;
  settings.max_steps = max_steps;
  settings.step_cycle_s = robot.step_cycle_s;
  settings.planner = loop::replanning_options(robot, epsilon, expansions);
  settings.view.unknown_is_free = true;
  settings.view.tall_m = robot.max_step_up;
  settings.view.margins = {kObstacleMargin, kObstacleMargin / 2, kObstacleMargin / 4};
  settings.view.flat_obstacles = true;
  return settings;
}

DemoRig make_demo_rig(const RobotModel& robot, bool tof, std::uint64_t seed) {
  DemoRig rig;
  const double head_scale = robot.chain.head_size.x() / 0.18;
  const double pitch = 60.0 * kPi / 180.0;
  rig.tof = tof;
  rig.camera_model = sim::head_camera_model();
  rig.depth_model = tof ? sim::swissranger_sr2() : sim::depth_camera_model();
  rig.T_head_camera = sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.10, 0.03, 0.02), pitch);
  rig.T_head_depth =
      tof ? sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.10, -0.04, 0.02), pitch)
          : sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.11, 0.0, 0.07), pitch - 0.1);
  rig.head_body = sim::marker_tree("head", "head", 0.12);
  rig.goal_body = sim::marker_tree("goal", "goal", 0.3);
  rig.camera_rays = sim::make_camera_rays(rig.camera_model, 1);
  // The ToF's four sub-rays a pixel blend at depth edges into mixed pixels, as a real one's do.
  rig.depth_rays = sim::make_camera_rays(rig.depth_model, tof ? 2 : 1);
  rig.tof_options.pattern_seed = seed * 7919 + 7;  // this sensor's own fixed offset pattern
  return rig;
}

// Colour classes as paper 000 made them: sample pixels of each coloured floor obstacle, here
// from a view straight down onto it with the robot's head camera.
Result<std::vector<ColourClass>> learn_classes(const sim::Scene& scene,
                                               const sim::CameraRays& rays) {
  auto traced = sim::TracedScene::build(scene, 0.0);
  if (!traced) return traced.error();
  std::vector<ColourClass> classes;
  for (std::size_t i = 0; i < scene.objects.size() && classes.size() < kMaxColourClasses; ++i) {
    const sim::SceneObject& o = scene.objects[i];
    if (!o.planar()) continue;
    const Pose T_obj = sim::object_transform(o, 0.0);
    Pose T_cam = Pose::Identity();
    T_cam.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T_cam.translation() = T_obj.translation() + Eigen::Vector3d(0, 0, 1.2);
    const ImageRGB8 image = sim::render_colour(*traced, rays, T_cam);
    const auto mask = sim::object_pixels(*traced, rays, T_cam, static_cast<int>(i));
    std::vector<std::array<std::uint8_t, 3>> samples;
    for (std::size_t p = 0; p < mask.size(); ++p) {
      if (mask[p])
        samples.push_back({image.pixels[3 * p], image.pixels[3 * p + 1], image.pixels[3 * p + 2]});
    }
    LearnOptions learn;
    learn.margin = 8;
    auto c = learn_colour_class(o.name, samples, learn);
    if (!c) return make_error("colour class " + o.name + ": " + c.message());
    classes.push_back(*c);
  }
  if (classes.empty()) return make_error("the scene has no coloured floor obstacle to learn");
  return classes;
}

Result<mapping::MapSettings> demo_map_settings(const DemoRig& rig, const GridSpec& grid,
                                               std::vector<ColourClass> classes) {
  mapping::MapSettings settings;
  settings.grid = grid;
  settings.classes = std::move(classes);
  settings.cameras = {mapping::CameraSensor{rig.camera_model}};
  mapping::RangeSensor range;
  range.camera = rig.depth_model;
  range.far = kDepthFar;
  // Points on surfaces steeper than 70 degrees are dropped: their heights only bound their
  // cells' tops from below.
  range.filters.steep_cos = static_cast<float>(std::cos(70.0 * kPi / 180.0));
  if (rig.tof) {
    // Paper 000's offset calibration, done at set-up as in the lab: frames of a flat wall at a
    // known distance, averaged against the plane (`stepmap calibrate tof`).
    auto mask = calibrate_tof_offsets(rig.depth_model, rig.tof_options);
    if (!mask) return make_error("ToF offset mask: " + mask.message());
    range.radial = true;
    range.offsets = std::move(*mask);
    range.filters.flying_jump = 0.03f;
    // Each cell keeps its highest point, so the ToF's range noise lifts the floor by a few mm
    // and roughens it past the feet's 1 cm flatness test; the 5x5 median smooths it.
    settings.median_radius = 2;
    settings.median_min_known = 13;
  }
  settings.ranges = {std::move(range)};
  return settings;
}

Result<loop::Percept> DemoPerception::perceive(const loop::Tick& tick) {
  const std::uint32_t k = tick.k;
  const double now = tick.now;
  const std::uint64_t seed = sensing_.seed;
  // The world now, as the sensors see it.
  auto t0 = Clock::now();
  const bool left_support = walk_.steps().back().left;
  auto legs = sim::leg_readings(walk_, now, seed, left_support);
  if (!legs)
    return make_error("the robot's legs at step " + std::to_string(k) + ": " + legs.message());
  const std::array<LegAngles, 2>& encoders = legs->encoders;
  const Pose T_world_head_true = walk_.head_at(now);
  const auto body_true =
      robot_body_boxes(robot_, walk_.pelvis_at(now), legs->truth[0], legs->truth[1]);
  auto traced = sim::TracedScene::build(scene_, now, body_true);
  if (!traced) return traced.error();
  sim::ColourOptions colour_options;
  colour_options.seed = seed;
  colour_options.frame = k;
  const Pose T_camera_true = T_world_head_true * rig_.T_head_camera;
  const Pose T_depth_true = T_world_head_true * rig_.T_head_depth;
  const ImageRGB8 image =
      sim::render_colour(*traced, rig_.camera_rays, T_camera_true, colour_options);
  DepthImage depth;
  if (rig_.tof) {
    sim::TofOptions tof_options = rig_.tof_options;
    tof_options.seed = seed;
    tof_options.frame = k;
    depth = sim::render_tof(*traced, rig_.depth_rays, T_depth_true, tof_options).range;
  } else {
    sim::DepthOptions depth_options;
    depth_options.seed = seed;
    depth_options.frame = k;
    depth = sim::render_z_depth(*traced, rig_.depth_rays, T_depth_true, depth_options);
  }
  const double render_s = seconds_since(t0);
  times_.render += render_s;
  last_view_ = LastView{k, now, T_camera_true, T_depth_true, body_true};

  // Localization: the head and the goal from mocap, the legs from the encoders.
  t0 = Clock::now();
  auto T_world_head = mocap_fit(rig_.head_body, T_world_head_true, seed, 41, k);
  const sim::Keyframe g =
      scene_.goal_path.empty() ? *scene_.goal : sim::path_at(scene_.goal_path, now);
  auto T_world_goal = mocap_fit(rig_.goal_body, upright_pose(g.x, g.y, 0.0, g.yaw), seed, 42, k);
  if (!T_world_head || !T_world_goal)
    return make_error("mocap: " +
                      (!T_world_head ? T_world_head.message() : T_world_goal.message()));
  const Pose T_world_pelvis = *T_world_head * pelvis_to_head(robot_.chain).inverse();
  const std::vector<BodyBox> body =
      robot_body_boxes(robot_, T_world_pelvis, encoders[0], encoders[1]);
  const Pose sole_left = T_world_pelvis * leg_forward(robot_.chain, true, encoders[0]).sole;
  const Pose sole_right = T_world_pelvis * leg_forward(robot_.chain, false, encoders[1]).sole;
  const double localize_s = seconds_since(t0);
  times_.localize += localize_s;

  // Both paths (one submit on the device); back come the occupancy grid and the height map,
  // and the mosaic for the pictures (every step for the video, else every fifth).
  t0 = Clock::now();
  const bool picture_frame = sensing_.video || k % 5 == 0;
  const mapping::CameraInput camera_input{0, image, *T_world_head * rig_.T_head_camera};
  const mapping::RangeInput range_input{0, depth.metres, *T_world_head * rig_.T_head_depth};
  mapping::MapFrame frame;
  frame.index = k;
  frame.body = body;
  frame.images = {&camera_input, 1};
  frame.ranges = {&range_input, 1};
  mapping::MapRequest want;
  want.occupancy = want.heights = true;
  want.mosaic = picture_frame;
  if (Status updated = maps_.update(frame, want); !updated)
    return make_error("step " + std::to_string(k) + ": " + updated.message());
  mosaic_fresh_ = picture_frame;
  const mapping::MapOutputs& maps = maps_.outputs();
  if (k < sensing_.keep_frames) {
    char name[48];
    std::snprintf(name, sizeof name, "occupancy_%03u.yaml", k);
    Status kept =
        write_occupancy_map((fs::path(sensing_.out) / "frames" / name).string(), maps.occupancy);
    std::snprintf(name, sizeof name, "height_%03u.yaml", k);
    if (kept)
      kept = write_height_map((fs::path(sensing_.out) / "frames" / name).string(), maps.heights);
    if (!kept) spdlog::warn("demo: frame {}: {}", k, kept.message());
  }
  const double maps_s = seconds_since(t0);
  times_.device += maps_s;
  // The report's map accuracy, every fifth frame: this frame's maps against the truth of this
  // instant over what the sensors saw.
  if (k % 5 == 0) {
    MapScore score = score_maps(*traced, maps.occupancy.grid, rig_.camera_rays, rig_.depth_rays,
                                *last_view_, maps.occupancy, maps.heights, kDepthFar);
    score.frame = k;
    scores_.push_back(score);
  }

  loop::Percept p;
  p.stance.support = left_support ? planner::Foot::Left : planner::Foot::Right;
  p.stance.left = {sole_left.translation().x(), sole_left.translation().y(), yaw_of(sole_left)};
  p.stance.right = {sole_right.translation().x(), sole_right.translation().y(), yaw_of(sole_right)};
  p.sole_z = {sole_left.translation().z(), sole_right.translation().z()};
  p.goal = *T_world_goal;
  p.occupancy = &maps.occupancy;
  p.heights = &maps.heights;
  const double stance_error =
      0.5 * ((sole_left.translation() - walk_.foot_at(now, true).translation()).head<2>().norm() +
             (sole_right.translation() - walk_.foot_at(now, false).translation()).head<2>().norm());
  stance_error_mm_ += 1000 * stance_error;
  (*tick.entry)["stance_error_mm"] = 1000 * stance_error;
  // This frame's stages for the charts; the loop adds its own "plan".
  (*tick.entry)["stage_ms"] = {
      {"render", 1000 * render_s}, {"localize", 1000 * localize_s}, {"maps", 1000 * maps_s}};
  return p;
}

const FloorMosaic* DemoPerception::mosaic() {
  if (!mosaic_fresh_) {
    mapping::MapRequest mosaic_only;
    mosaic_only.mosaic = true;
    mosaic_fresh_ = maps_.fetch(mosaic_only).ok();
  }
  return mosaic_fresh_ ? &maps_.outputs().mosaic : nullptr;
}

const std::vector<MapScore>& DemoPerception::final_scores() {
  // The last frame's maps against the world of that instant, if it was not scored.
  if (last_view_ && (scores_.empty() || scores_.back().frame != last_view_->frame)) {
    auto traced = sim::TracedScene::build(scene_, last_view_->t, last_view_->body);
    if (traced) {
      const mapping::MapOutputs& maps = maps_.outputs();
      MapScore score = score_maps(*traced, maps.occupancy.grid, rig_.camera_rays, rig_.depth_rays,
                                  *last_view_, maps.occupancy, maps.heights, kDepthFar);
      score.frame = last_view_->frame;
      scores_.push_back(score);
    }
  }
  return scores_;
}

loop::GoalPolicy::Decision MocapGoal::update(const loop::Tick& tick, const loop::Percept& percept,
                                             const OccupancyGrid&,
                                             planner::FootstepPlanner& planner) {
  const Pose& marker = *percept.goal;
  if (!goal_seen_ || (goal_seen_->translation() - marker.translation()).norm() > 0.05 ||
      std::abs(std::remainder(yaw_of(*goal_seen_) - yaw_of(marker), 2 * kPi)) > 0.1) {
    const planner::Stance goal =
        planner::stance_at(marker.translation().x(), marker.translation().y(), yaw_of(marker),
                           planner::Foot::Left, robot_.stance_width);
    if (auto set = planner.set_goal(goal); !set) {
      spdlog::warn("demo: step {}: goal refused: {}", tick.k, set.message());
      return {goal_seen_.has_value(), false, set.message()};
    }
    goal_seen_ = marker;
    (*tick.entry)["goal"] = {goal.left.x, goal.left.y, goal.left.theta};
  }
  return {goal_seen_.has_value(), false, {}};
}

DemoObserver::~DemoObserver() {
  if (progress_shown_) std::fprintf(stderr, "\n");
}

void DemoObserver::before_frame(const loop::Tick& tick) {
  nlohmann::json& entry = *tick.entry;
  const double now = tick.now;
  if (tick.k == 5 && tick.previous) {
    const auto at =
        sim::first_beyond(planned_landings(*tick.previous), feet_midpoint(walk_, now), 0.8);
    for (std::size_t i = 0; at && i < scene_.objects.size(); ++i) {
      if (scene_.objects[i].name != "box_a") continue;
      sim::put_down(scene_, i, *at);
      entry["event"] = "box_a put onto the path at (" + std::to_string(at->x()) + ", " +
                       std::to_string(at->y()) + ")";
    }
  }
  // The experimenters carrying the crossing obstacles do not run the robot over: one that would
  // come within kHoldDistance of a sole, or of the next planned landings, in the next two step
  // cycles is put down where it is.
  std::vector<Eigen::Vector2d> feet = {walk_.foot_at(now, true).translation().head<2>(),
                                       walk_.foot_at(now, false).translation().head<2>()};
  if (tick.previous) {
    const std::vector<Eigen::Vector2d> planned = planned_landings(*tick.previous);
    feet.insert(
        feet.end(), planned.begin(),
        planned.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(2, planned.size())));
  }
  const double cycle = robot_.step_cycle_s;
  for (std::size_t i :
       sim::hold_short_of(scene_, now, feet, 2 * cycle, 0.25 * cycle, kHoldDistance)) {
    const sim::SceneObject& object = scene_.objects[i];
    entry["event"] = object.name + " held at (" + std::to_string(object.x) + ", " +
                     std::to_string(object.y) + "), short of the robot";
  }
}

void DemoObserver::decided(const loop::Tick& tick, const loop::Percept& percept,
                           const planner::FootstepPlanner& planner,
                           const std::vector<planner::Footstep>& plan, bool at_goal) {
  const bool keyframe = tick.k % 5 == 0 || at_goal;
  if (!film_.wants(keyframe)) return;
  const FloorMosaic* floor = perception_.mosaic();
  if (!floor) return;
  const planner::Stance goal = planner.goal();
  film_.add(draw_floor(*floor, *percept.occupancy, *percept.heights, robot_, plan, taken_, &goal),
            tick.k, keyframe);
}

void DemoObserver::no_plan(const loop::Tick& tick, const loop::Percept& percept,
                           const std::string& reason, const OccupancyGrid& view_occupancy,
                           const HeightMap& view_heights, bool first) {
  spdlog::warn("demo: step {}: no plan: {}", tick.k, reason);
  if (!first) return;
  // The maps the planner refused, for looking into why (stepmap plan reads them).
  const fs::path out(settings_.out);
  (void)write_occupancy_map((out / "no_plan_occupancy.yaml").string(), view_occupancy);
  (void)write_height_map((out / "no_plan_height.yaml").string(), view_heights);
  const planner::Stance& s = percept.stance;
  (*tick.entry)["no_plan_stance"] = {{"left", {s.left.x, s.left.y, s.left.theta}},
                                     {"right", {s.right.x, s.right.y, s.right.theta}},
                                     {"support", planner::to_string(s.support)}};
}

void DemoObserver::stepped(const loop::Tick& tick, const loop::Percept& percept,
                           const loop::Landing& landing, const planner::PlanResult&) {
  taken_.push_back({landing.x, landing.y, landing.yaw});
  // Progress on a terminal: the steps against the limit, and the time left at this pace.
  if (!settings_.progress || !isatty(STDERR_FILENO)) return;
  const double done = double(tick.k + 1) / double(settings_.max_steps + 1);
  const double left = seconds_since(wall0_) * (1 - done) / done;
  const int bar = static_cast<int>(30 * done);
  std::fprintf(stderr, "\r[%-30s] step %u/%u, %.1f m to the goal, at most %.0f s left ",
               std::string(static_cast<std::size_t>(bar), '#').c_str(), tick.k + 1,
               settings_.max_steps,
               std::hypot(landing.x - percept.goal->translation().x(),
                          landing.y - percept.goal->translation().y()),
               left);
  progress_shown_ = true;
}

}  // namespace stepmap::apps
