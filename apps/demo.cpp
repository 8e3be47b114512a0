#include "apps/demo.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include <unistd.h>

#include "apps/closed_loop.h"
#include "calib/tof_offsets.h"
#include "core/colour_classes.h"
#include "core/floor_mosaic.h"
#include "core/grid_spec.h"
#include "core/height_map.h"
#include "core/image_io.h"
#include "core/occupancy_grid.h"
#include "core/robot_body.h"
#include "core/robot_model.h"
#include "localize/rigid_body.h"
#include "mapping/map_builder.h"
#include "planner/planner.h"
#include "reference/warp_ground.h"
#include "sim/mocap_sim.h"
#include "sim/scene.h"
#include "sim/sensors.h"
#include "sim/tracer.h"
#include "sim/walk.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
// The depth sensor's interval: beyond 3 m its noise (growing with the square of the range) makes
// floor cells look uneven to the foothold test.
constexpr float kDepthFar = 3.0f;
// Camera obstacles grow by this for the planner: the map's cells, the stance's error, and the
// room a moving obstacle covers while the foot swings.
constexpr double kObstacleMargin = 0.12;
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

struct Picture {
  cv::Mat image;  // BGR, the floor grid scaled
  int scale = 3;
};

// The floor as the robot knows it: the mosaic, obstacles tinted red (camera) and blue (depth
// heights over 5 cm), the plan's soles yellow, the steps taken white, the goal magenta.
Picture draw_floor(const FloorMosaic& mosaic, const OccupancyGrid& occupancy,
                   const HeightMap& heights, const RobotModel& robot,
                   const std::vector<planner::Footstep>& plan,
                   const std::vector<std::array<double, 3>>& taken, const planner::Stance* goal) {
  const GridSpec& g = mosaic.grid;
  const ImageRGB8 floor = mosaic_to_image(mosaic);
  Picture pic;
  cv::Mat small(static_cast<int>(g.height), static_cast<int>(g.width), CV_8UC3);
  for (std::uint32_t r = 0; r < g.height; ++r) {
    for (std::uint32_t c = 0; c < g.width; ++c) {
      const std::uint8_t* px = floor.at(c, r);
      const std::uint32_t j = g.height - 1 - r;  // image row 0 = the highest y
      const std::size_t cell = g.index(c, j);
      double b = px[2], gr = px[1], rd = px[0];
      if (occupancy.cells[cell] == kOccOccupied) rd = 0.5 * rd + 127, gr *= 0.5, b *= 0.5;
      const float h = heights.height[cell];
      if (std::isfinite(h) && h > 0.05f) b = 0.4 * b + 150, gr *= 0.5, rd *= 0.4;
      small.at<cv::Vec3b>(static_cast<int>(r), static_cast<int>(c)) =
          cv::Vec3b(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(gr),
                    static_cast<std::uint8_t>(rd));
    }
  }
  cv::resize(small, pic.image, {}, pic.scale, pic.scale, cv::INTER_NEAREST);
  auto to_px = [&](double x, double y) {
    return cv::Point(
        static_cast<int>(std::lround((x - g.x0) / g.resolution * pic.scale)),
        static_cast<int>(std::lround((g.y0 + g.height_m() - y) / g.resolution * pic.scale)));
  };
  auto sole = [&](double x, double y, double yaw, const cv::Scalar& colour, int thickness) {
    const Eigen::Rotation2Dd R(yaw);
    std::vector<cv::Point> pts;
    for (const auto& c : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                          Eigen::Vector2d(1, -1)}) {
      const Eigen::Vector2d p =
          Eigen::Vector2d(x, y) +
          R * Eigen::Vector2d(c.x() * robot.foot_length / 2, c.y() * robot.foot_width / 2);
      pts.push_back(to_px(p.x(), p.y()));
    }
    cv::polylines(pic.image, pts, true, colour, thickness);
  };
  for (const auto& s : taken) sole(s[0], s[1], s[2], cv::Scalar(255, 255, 255), 1);
  for (const planner::Footstep& s : plan)
    sole(s.pose.x, s.pose.y, s.pose.theta, cv::Scalar(40, 220, 240), 1);
  if (goal) {
    sole(goal->left.x, goal->left.y, goal->left.theta, cv::Scalar(220, 40, 220), 2);
    sole(goal->right.x, goal->right.y, goal->right.theta, cv::Scalar(220, 40, 220), 2);
  }
  return pic;
}

// The planner's view of the maps: what no sensor has seen yet is taken as open floor (the
// robot replans as it sees more); the camera's obstacles are flat (stepped over, never on).
void planner_maps(const OccupancyGrid& camera, const HeightMap& depth, OccupancyGrid& occupancy,
                  HeightMap& heights) {
  occupancy = camera;
  heights = depth;
  for (std::size_t c = 0; c < occupancy.cells.size(); ++c) {
    if (occupancy.cells[c] == kOccUnknown) occupancy.cells[c] = kOccFree;
    if (!std::isfinite(heights.height[c])) heights.height[c] = 0.0f;
  }
}

// Where the sensors were at the last frame, and the robot's true body then, for the scoring.
struct LastView {
  std::uint32_t frame = 0;
  double t = 0;
  Pose T_world_camera = Pose::Identity(), T_world_depth = Pose::Identity();
  std::vector<BodyBox> body;
};

struct MapScore {
  std::uint32_t frame = 0;
  double height_rmse = 0, height_coverage = 0, obstacle_iou = 0, camera_coverage = 0;
  std::size_t height_cells = 0, camera_cells = 0, obstacle_cells = 0, obstacle_common = 0;
  double height_sq_sum = 0;
};

MapScore score_maps(const sim::TracedScene& world, const GridSpec& grid,
                    const sim::CameraRays& camera_rays, const sim::CameraRays& depth_rays,
                    const LastView& view, const OccupancyGrid& camera_map, const HeightMap& heights,
                    double depth_far) {
  MapScore m;
  const HeightMap truth = sim::truth_height_map(world, grid, 3);
  const sim::FloorTruth floor = sim::truth_floor(world, grid, 3);
  // The camera's view less its edge, two cells deep: a cell the frame saw only in part (at the
  // image's border, or beside the robot's legs, which the warp masks with a margin) is not written
  // by the warp, and a sliver of an obstacle there would score as missed.
  const auto camera_view = sim::seen_floor_cells(world, camera_rays, view.T_world_camera, grid);
  std::vector<std::uint8_t> camera_seen(camera_view.size(), 0);
  for (std::uint32_t j = 2; j + 2 < grid.height; ++j) {
    for (std::uint32_t i = 2; i + 2 < grid.width; ++i) {
      bool all = true;
      for (int dj = -2; dj <= 2 && all; ++dj)
        for (int di = -2; di <= 2 && all; ++di)
          all =
              camera_view[grid.index(std::uint32_t(int(i) + di), std::uint32_t(int(j) + dj))] != 0;
      camera_seen[grid.index(i, j)] = all ? 1 : 0;
    }
  }
  // Nor does the warp write a cell whose line of sight passes within its margin (3 cm) of the
  // robot's own boxes (by design: at the robot's feet that floor shows a leg as often as not).
  const Eigen::Vector3d eye = view.T_world_camera.translation();
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t c = grid.index(i, j);
      if (camera_seen[c] &&
          line_of_sight_blocked(eye, grid.x0 + (i + 0.5) * grid.resolution,
                                grid.y0 + (j + 0.5) * grid.resolution, view.body, 0.03))
        camera_seen[c] = 0;
    }
  }
  const auto depth_seen =
      sim::seen_top_cells(world, depth_rays, view.T_world_depth, truth, depth_far);
  // Cells within 10 cm of a solid obstacle's footprint: the solid layer grown as the planner's
  // margins are.
  OccupancyGrid near_solid = OccupancyGrid::filled(grid, kOccFree);
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    if (floor.solid[c]) near_solid.cells[c] = kOccOccupied;
  }
  inflate_occupied(near_solid, 0.10);
  double sum = 0;
  std::size_t depth_total = 0, inter = 0, uni = 0, camera_mapped = 0;
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    if (depth_seen[c]) {
      ++depth_total;
      if (std::isfinite(heights.height[c]) && std::isfinite(truth.height[c])) {
        const double d = heights.height[c] - truth.height[c];
        sum += d * d;
        ++m.height_cells;
      }
    }
    if (!camera_seen[c] || near_solid.cells[c] == kOccOccupied) continue;
    ++m.camera_cells;
    if (camera_map.cells[c] == kOccUnknown) continue;
    ++camera_mapped;
    const bool mapped = camera_map.cells[c] == kOccOccupied, real = floor.patch[c] != 0;
    inter += mapped && real;
    uni += mapped || real;
  }
  m.height_rmse = m.height_cells ? std::sqrt(sum / double(m.height_cells)) : 0.0;
  m.height_coverage = depth_total ? double(m.height_cells) / double(depth_total) : 0.0;
  m.camera_coverage = m.camera_cells ? double(camera_mapped) / double(m.camera_cells) : 0.0;
  m.obstacle_iou = uni ? double(inter) / double(uni) : 1.0;
  m.obstacle_cells = uni;
  m.obstacle_common = inter;
  m.height_sq_sum = sum;
  return m;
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

struct StageTimes {
  double render = 0, localize = 0, device = 0, plan = 0, total = 0;
};

}  // namespace

int run_demo(const DemoOptions& o) {
  // Everything that can be refused, before any work.
  auto loaded = sim::load_scene(o.scene);
  if (!loaded) {
    spdlog::error("demo: {}", loaded.message());
    return 2;
  }
  sim::Scene scene = *loaded;
  auto robot = load_robot(o.robot);
  if (!robot) {
    spdlog::error("demo: {}", robot.message());
    return 2;
  }
  auto grid = parse_grid(o.grid);
  if (!grid) {
    spdlog::error("demo: --grid: {}", grid.message());
    return 2;
  }
  if (!scene.goal) {
    spdlog::error("demo: scene '{}' has no goal", scene.name);
    return 2;
  }
  if (o.range_sensor != "tof" && o.range_sensor != "depth") {
    spdlog::error("demo: --range-sensor {}: not a range sensor (tof or depth)", o.range_sensor);
    return 2;
  }
  if (o.backend != "vulkan" && o.backend != "reference") {
    spdlog::error("demo: --backend {}: not a backend (vulkan or reference)", o.backend);
    return 2;
  }
  if (o.steps == 0 || !(o.epsilon >= 1)) {
    spdlog::error("demo: --steps must be positive and --epsilon at least 1");
    return 2;
  }
  for (const sim::SceneObject& object : scene.objects) {
    if (sim::footprint_distance(object, 0.0, Eigen::Vector2d(scene.goal->x, scene.goal->y)) <
        robot->foot_length / 2) {
      spdlog::error("demo: the goal ({:.2f}, {:.2f}) lies on obstacle '{}'", scene.goal->x,
                    scene.goal->y, object.name);
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(o.keep_frames > 0 ? fs::path(o.out) / "frames" : fs::path(o.out), ec);
  if (ec || !std::ofstream(fs::path(o.out) / "report.md")) {
    spdlog::error("demo: {}: cannot write the output folder", o.out);
    return 2;
  }

  // The robot's sensors (paper 000: a head camera and a range sensor, 60 degrees down), each on
  // its mocap body on the head, and the goal's body.
  const double head_scale = robot->chain.head_size.x() / 0.18;
  const double pitch = 60.0 * kPi / 180.0;
  const CameraModel camera_model = sim::head_camera_model();
  const bool tof = o.range_sensor == "tof";
  const CameraModel depth_model = tof ? sim::swissranger_sr2() : sim::depth_camera_model();
  const Pose T_head_camera =
      sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.10, 0.03, 0.02), pitch);
  const Pose T_head_depth =
      tof ? sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.10, -0.04, 0.02), pitch)
          : sim::head_sensor_pose(head_scale * Eigen::Vector3d(0.11, 0.0, 0.07), pitch - 0.1);
  const MocapBody head_body = sim::marker_tree("head", "head", 0.12);
  const MocapBody goal_body = sim::marker_tree("goal", "goal", 0.3);
  const sim::CameraRays camera_rays = sim::make_camera_rays(camera_model, 1);
  // The ToF's four sub-rays a pixel blend at depth edges into mixed pixels, as a real one's do.
  const sim::CameraRays depth_rays = sim::make_camera_rays(depth_model, tof ? 2 : 1);
  sim::TofOptions tof_options;
  tof_options.pattern_seed = o.seed * 7919 + 7;  // this sensor's own fixed offset pattern
  auto classes = learn_classes(scene, camera_rays);
  if (!classes) {
    spdlog::error("demo: {}", classes.message());
    return 2;
  }

  // The maps: both paths on the device in one submit per frame, or their scalar references.
  mapping::MapSettings map_settings;
  map_settings.grid = *grid;
  map_settings.classes = *classes;
  map_settings.cameras = {mapping::CameraSensor{camera_model}};
  mapping::RangeSensor range_sensor;
  range_sensor.camera = depth_model;
  range_sensor.far = kDepthFar;
  // Points on surfaces steeper than 70 degrees are dropped: their heights only bound their
  // cells' tops from below.
  range_sensor.filters.steep_cos = static_cast<float>(std::cos(70.0 * std::numbers::pi / 180.0));
  if (tof) {
    // Paper 000's offset calibration, done at set-up as in the lab: frames of a flat wall at a
    // known distance, averaged against the plane (`stepmap calibrate tof`).
    auto mask = calibrate_tof_offsets(depth_model, tof_options);
    if (!mask) {
      spdlog::error("demo: ToF offset mask: {}", mask.message());
      return 1;
    }
    range_sensor.radial = true;
    range_sensor.offsets = std::move(*mask);
    range_sensor.filters.flying_jump = 0.03f;
  }
  map_settings.ranges = {std::move(range_sensor)};
  map_settings.device = o.device;
  map_settings.validate = o.validate;
  auto maps = mapping::create_map_builder(o.backend, map_settings);
  if (!maps) {
    spdlog::error("demo: {}", maps.message());
    return 3;
  }
  mapping::MapBuilder& map_builder = **maps;

  // The walk the robot executes, one planned step at a time.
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
  std::optional<Pose> goal_seen;  // the goal pose the planner's goal was made from

  cv::VideoWriter video;
  std::vector<std::array<double, 3>> taken;
  nlohmann::json log = nlohmann::json::array();
  std::ofstream csv(fs::path(o.out) / "footsteps.csv");
  csv << "step,t,foot,x,y,theta,planned_x,planned_y,planned_theta,clearance_m\n";
  struct Totals {
    std::size_t steps = 0, replans = 0, reused = 0, no_plan = 0, overruns = 0, collisions = 0,
                relaxed = 0;
    double min_clearance = std::numeric_limits<double>::infinity();
    double stance_error_mm = 0;
    StageTimes t;
  } totals;
  bool reached = false;
  std::string stop_reason;
  double now = 0;
  OccupancyGrid camera_map;
  HeightMap depth_map;
  std::optional<LastView> last_view;  // the last frame's sensor poses, for the scoring only
  std::vector<MapScore> scores;
  const auto wall0 = Clock::now();
  bool mosaic_fresh = false;  // the builder's mosaic is this step's
  for (std::uint32_t k = 0; k <= o.steps; ++k) {
    const auto step0 = Clock::now();
    nlohmann::json entry{{"k", k}, {"t", now}};
    // The experimenter: a box put onto the robot's current path, 0.8 m ahead of it.
    if (k == 5 && previous) {
      const Eigen::Vector2d here =
          0.5 * (walk.foot_at(now, true).translation() + walk.foot_at(now, false).translation())
                    .head<2>();
      for (const planner::Footstep& s : previous->steps) {
        if ((Eigen::Vector2d(s.pose.x, s.pose.y) - here).norm() < 0.8) continue;
        for (sim::SceneObject& object : scene.objects) {
          if (object.name != "box_a") continue;
          object.x = s.pose.x;
          object.y = s.pose.y;
          object.path.clear();
          entry["event"] = "box_a put onto the path at (" + std::to_string(s.pose.x) + ", " +
                           std::to_string(s.pose.y) + ")";
        }
        break;
      }
    }

    // The experimenters carrying the crossing obstacles do not run the robot over: one that would
    // come within kHoldDistance of a sole, or of the next planned landings, in the next two step
    // cycles is put down where it is (a run-time edit of the scene; the robot only sees it).
    {
      std::vector<Eigen::Vector2d> feet = {walk.foot_at(now, true).translation().head<2>(),
                                           walk.foot_at(now, false).translation().head<2>()};
      if (previous) {
        for (std::size_t i = 0; i < std::min<std::size_t>(2, previous->steps.size()); ++i)
          feet.emplace_back(previous->steps[i].pose.x, previous->steps[i].pose.y);
      }
      for (sim::SceneObject& object : scene.objects) {
        if (object.path.empty()) continue;
        bool close = false;
        for (double ahead = 0; ahead <= 2 * robot->step_cycle_s + 1e-9 && !close;
             ahead += 0.25 * robot->step_cycle_s) {
          for (const Eigen::Vector2d& p : feet)
            close = close || sim::footprint_distance(object, now + ahead, p) < kHoldDistance;
        }
        if (!close) continue;
        const Pose T = sim::object_transform(object, now);
        object.x = T.translation().x();
        object.y = T.translation().y();
        object.yaw = yaw_of(T);
        object.path.clear();
        entry["event"] = object.name + " held at (" + std::to_string(object.x) + ", " +
                         std::to_string(object.y) + "), short of the robot";
      }
    }

    // The world now, as the sensors see it.
    auto t0 = Clock::now();
    const bool left_support = walk.steps().back().left;
    auto legs = sim::leg_readings(walk, now, o.seed, left_support);
    if (!legs) {
      spdlog::error("demo: the robot's legs at step {}: {}", k, legs.message());
      return 1;
    }
    const std::array<LegAngles, 2>& encoders = legs->encoders;
    const Pose T_world_head_true = walk.head_at(now);
    const auto body_true =
        robot_body_boxes(*robot, walk.pelvis_at(now), legs->truth[0], legs->truth[1]);
    auto traced = sim::TracedScene::build(scene, now, body_true);
    if (!traced) {
      spdlog::error("demo: {}", traced.message());
      return 1;
    }
    sim::ColourOptions colour_options;
    colour_options.seed = o.seed;
    colour_options.frame = k;
    const ImageRGB8 image =
        sim::render_colour(*traced, camera_rays, T_world_head_true * T_head_camera, colour_options);
    DepthImage depth;
    if (tof) {
      tof_options.seed = o.seed;
      tof_options.frame = k;
      depth =
          sim::render_tof(*traced, depth_rays, T_world_head_true * T_head_depth, tof_options).range;
    } else {
      sim::DepthOptions depth_options;
      depth_options.seed = o.seed;
      depth_options.frame = k;
      depth =
          sim::render_z_depth(*traced, depth_rays, T_world_head_true * T_head_depth, depth_options);
    }
    totals.t.render += seconds_since(t0);
    last_view = LastView{k, now, T_world_head_true * T_head_camera,
                         T_world_head_true * T_head_depth, body_true};

    // Localization: the head and the goal from mocap, the legs from the encoders.
    t0 = Clock::now();
    auto T_world_head = mocap_fit(head_body, T_world_head_true, o.seed, 41, k);
    const sim::Keyframe g =
        scene.goal_path.empty() ? *scene.goal : sim::path_at(scene.goal_path, now);
    auto T_world_goal = mocap_fit(goal_body, upright_pose(g.x, g.y, 0.0, g.yaw), o.seed, 42, k);
    if (!T_world_head || !T_world_goal) {
      spdlog::error("demo: mocap: {}",
                    !T_world_head ? T_world_head.message() : T_world_goal.message());
      return 1;
    }
    const Pose T_world_pelvis = *T_world_head * pelvis_to_head(robot->chain).inverse();
    const std::vector<BodyBox> body =
        robot_body_boxes(*robot, T_world_pelvis, encoders[0], encoders[1]);
    const Pose sole_left = T_world_pelvis * leg_forward(robot->chain, true, encoders[0]).sole;
    const Pose sole_right = T_world_pelvis * leg_forward(robot->chain, false, encoders[1]).sole;
    totals.t.localize += seconds_since(t0);

    // Both paths (one submit on the device); back come the occupancy grid and the height map,
    // and the mosaic for the pictures (every step for the video, else every fifth).
    t0 = Clock::now();
    const bool picture_frame = o.video || k % 5 == 0;
    const mapping::CameraInput camera_input{0, image, *T_world_head * T_head_camera};
    const mapping::RangeInput range_input{0, depth.metres, *T_world_head * T_head_depth};
    mapping::MapFrame frame;
    frame.index = k;
    frame.body = body;
    frame.images = {&camera_input, 1};
    frame.ranges = {&range_input, 1};
    mapping::MapRequest want;
    want.occupancy = want.heights = true;
    want.mosaic = picture_frame;
    if (Status updated = map_builder.update(frame, want); !updated) {
      spdlog::error("demo: step {}: {}", k, updated.message());
      return 1;
    }
    mosaic_fresh = picture_frame;
    camera_map = map_builder.outputs().occupancy;
    depth_map = map_builder.outputs().heights;
    if (k < o.keep_frames) {
      char name[48];
      std::snprintf(name, sizeof name, "occupancy_%03u.yaml", k);
      Status kept = write_occupancy_map((fs::path(o.out) / "frames" / name).string(), camera_map);
      std::snprintf(name, sizeof name, "height_%03u.yaml", k);
      if (kept) kept = write_height_map((fs::path(o.out) / "frames" / name).string(), depth_map);
      if (!kept) spdlog::warn("demo: frame {}: {}", k, kept.message());
    }
    totals.t.device += seconds_since(t0);
    // The report's map accuracy, every fifth frame: this frame's maps against the truth of this
    // instant over what the sensors saw (scoring only; nothing in the loop reads it).
    if (k % 5 == 0) {
      MapScore score = score_maps(*traced, *grid, camera_rays, depth_rays, *last_view, camera_map,
                                  depth_map, kDepthFar);
      score.frame = k;
      scores.push_back(score);
    }

    // Planning from the stance the robot knows.
    t0 = Clock::now();
    planner::Stance stance;
    stance.support = left_support ? planner::Foot::Left : planner::Foot::Right;
    stance.left = {sole_left.translation().x(), sole_left.translation().y(), yaw_of(sole_left)};
    stance.right = {sole_right.translation().x(), sole_right.translation().y(), yaw_of(sole_right)};
    const double stance_error =
        0.5 *
        ((sole_left.translation() - walk.foot_at(now, true).translation()).head<2>().norm() +
         (sole_right.translation() - walk.foot_at(now, false).translation()).head<2>().norm());
    totals.stance_error_mm += 1000 * stance_error;
    entry["stance_error_mm"] = 1000 * stance_error;
    OccupancyGrid plan_occupancy;
    HeightMap plan_heights;
    auto make_plan_maps = [&](double margin) {
      planner_maps(camera_map, depth_map, plan_occupancy, plan_heights);
      // What is too tall to step onto gets the same margin as the camera's obstacles: the
      // planner would otherwise set a sole down on the last cell before a box's edge, and the
      // depth map's edge is a cell and the stance error away from the real one.
      for (std::size_t c = 0; c < plan_occupancy.cells.size(); ++c) {
        if (plan_heights.height[c] > robot->max_step_up) plan_occupancy.cells[c] = kOccOccupied;
      }
      inflate_occupied(plan_occupancy, margin);
      // Where the robot stands is floor it stands on, whatever moved onto the map there since,
      // and at the height its legs say (the depth map's cells under a sole are the last it saw
      // of them, often a leg or the edge of something near).
      stand_on_soles(*robot, planner_options, {stance.left, stance.right},
                     {sole_left.translation().z(), sole_right.translation().z()}, plan_occupancy,
                     &plan_heights);
    };
    make_plan_maps(kObstacleMargin);
    if (!footstep_planner) {
      auto terrain = planner::Terrain::create(plan_occupancy, plan_heights, true);
      if (!terrain) {
        spdlog::error("demo: {}", terrain.message());
        return 1;
      }
      auto created = planner::FootstepPlanner::create(*robot, std::move(*terrain), planner_options);
      if (!created) {
        spdlog::error("demo: {}", created.message());
        return 1;
      }
      footstep_planner.emplace(std::move(*created));
    } else if (auto updated = footstep_planner->update_maps(&plan_occupancy, &plan_heights);
               !updated) {
      spdlog::error("demo: {}", updated.message());
      return 1;
    }
    // The goal stance at the goal marker, redone when it moves.
    if (!goal_seen || (goal_seen->translation() - T_world_goal->translation()).norm() > 0.05 ||
        std::abs(std::remainder(yaw_of(*goal_seen) - yaw_of(*T_world_goal), 2 * kPi)) > 0.1) {
      const planner::Stance goal =
          planner::stance_at(T_world_goal->translation().x(), T_world_goal->translation().y(),
                             yaw_of(*T_world_goal), planner::Foot::Left, robot->stance_width);
      if (auto set = footstep_planner->set_goal(goal); !set) {
        spdlog::warn("demo: step {}: goal refused: {}", k, set.message());
        entry["goal_refused"] = set.message();
      } else {
        goal_seen = *T_world_goal;  // replan() follows a moved goal, keeping what still holds
        entry["goal"] = {goal.left.x, goal.left.y, goal.left.theta};
      }
    }
    if (!goal_seen) {
      log.push_back(entry);
      now += robot->step_cycle_s;
      continue;
    }
    planner::PlanResult plan =
        previous ? footstep_planner->replan(stance, *previous) : footstep_planner->plan(stance);
    // Boxed in by the margins (an obstacle seen late, or set down next to the robot): step out
    // on smaller ones, never on none. The full margin is back at the next step.
    for (const double margin : {kObstacleMargin / 2, kObstacleMargin / 4}) {
      if (!plan.steps.empty() || plan.status == planner::PlanStatus::Found) break;
      make_plan_maps(margin);
      if (!footstep_planner->update_maps(&plan_occupancy, &plan_heights)) break;
      plan = footstep_planner->plan(stance);
      entry["margin_m"] = margin;
      ++totals.relaxed;
    }
    totals.t.plan += seconds_since(t0);
    ++totals.replans;
    totals.reused += plan.reused_steps > 0 ? 1 : 0;
    totals.overruns += plan.time_s > planner_options.deadline_s + 0.001 ? 1 : 0;
    entry["plan"] = plan_summary_json(plan);
    const bool at_goal = footstep_planner->at_goal(stance) ||
                         (plan.status == planner::PlanStatus::Found && plan.steps.empty());
    // A picture of the floor as the robot knows it, for the video and the keyframes.
    const bool keyframe = k % 5 == 0 || at_goal;
    if (picture_frame || keyframe) {
      mapping::MapRequest mosaic_only;
      mosaic_only.mosaic = true;
      const Status fetched = mosaic_fresh ? ok_status() : map_builder.fetch(mosaic_only);
      mosaic_fresh = mosaic_fresh || fetched.ok();
      const FloorMosaic* floor_now = fetched ? &map_builder.outputs().mosaic : nullptr;
      if (floor_now) {
        const planner::Stance goal_stance = footstep_planner->goal();
        const Picture pic =
            draw_floor(*floor_now, camera_map, depth_map, *robot, plan.steps, taken, &goal_stance);
        if (o.video) {
          if (!video.isOpened()) {
            video.open((fs::path(o.out) / "demo.mp4").string(),
                       cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 4.0, pic.image.size());
            if (!video.isOpened()) spdlog::warn("demo: no MP4 writer here; keyframes only");
          }
          if (video.isOpened()) video.write(pic.image);
        }
        if (keyframe) {
          char name[32];
          std::snprintf(name, sizeof name, "step_%03u.png", k);
          cv::imwrite((fs::path(o.out) / name).string(), pic.image);
        }
      }
    }
    if (at_goal) {
      reached = true;
      entry["at_goal"] = true;
      log.push_back(entry);
      break;
    }
    if (k == o.steps) {
      stop_reason = "the step limit (" + std::to_string(o.steps) + ") was reached";
      log.push_back(entry);
      break;
    }
    if (plan.steps.empty()) {
      spdlog::warn("demo: step {}: no plan: {}", k, plan.reason);
      if (totals.no_plan == 0) {
        // The maps the planner refused, for looking into why (stepmap plan reads them).
        (void)write_occupancy_map((fs::path(o.out) / "no_plan_occupancy.yaml").string(),
                                  plan_occupancy);
        (void)write_height_map((fs::path(o.out) / "no_plan_height.yaml").string(), plan_heights);
        entry["no_plan_stance"] = {{"left", {stance.left.x, stance.left.y, stance.left.theta}},
                                   {"right", {stance.right.x, stance.right.y, stance.right.theta}},
                                   {"support", planner::to_string(stance.support)}};
      }
      ++totals.no_plan;
      previous.reset();
      log.push_back(entry);
      now += robot->step_cycle_s;
      if (totals.no_plan > 10) {
        stop_reason = "no plan for ten cycles: " + plan.reason;
        break;
      }
      continue;
    }
    // Execute the first step, with 5 mm and 1 degree of error.
    const planner::Footstep& next = plan.steps[0];
    const TakenStep step = take_step(walk, scene, *robot, next, now, 0.005, o.seed, 51, k);
    now = step.landed_at;
    totals.min_clearance = std::min(totals.min_clearance, step.clearance_m);
    totals.collisions += step.clearance_m <= 0 ? 1 : 0;
    ++totals.steps;
    taken.push_back({step.x, step.y, step.yaw});
    entry["step"] = {{"foot", step.left ? "left" : "right"},
                     {"x", step.x},
                     {"y", step.y},
                     {"theta", step.yaw},
                     {"clearance_m", step.clearance_m}};
    csv << k << ',' << now << ',' << (step.left ? "left" : "right") << ',' << step.x << ','
        << step.y << ',' << step.yaw << ',' << next.pose.x << ',' << next.pose.y << ','
        << next.pose.theta << ',' << step.clearance_m << '\n';
    log.push_back(entry);
    previous = std::move(plan);
    totals.t.total += seconds_since(step0);
    // Progress on a terminal: the steps against the limit, and the time left at this pace.
    if (!o.quiet && isatty(STDERR_FILENO)) {
      const double done = double(k + 1) / double(o.steps + 1);
      const double left = seconds_since(wall0) * (1 - done) / done;
      const int bar = static_cast<int>(30 * done);
      std::fprintf(stderr, "\r[%-30s] step %u/%u, %.1f m to the goal, at most %.0f s left ",
                   std::string(static_cast<std::size_t>(bar), '#').c_str(), k + 1, o.steps,
                   std::hypot(step.x - T_world_goal->translation().x(),
                              step.y - T_world_goal->translation().y()),
                   left);
    }
  }
  if (!o.quiet && isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  const double wall_s = seconds_since(wall0);

  // The final maps: the camera's occupancy and the last frame's median-filtered height map.
  const HeightMap& final_heights = depth_map;
  Status written = write_occupancy_map((fs::path(o.out) / "occupancy.yaml").string(), camera_map);
  if (written)
    written = write_height_map((fs::path(o.out) / "height.yaml").string(), final_heights);
  if (!written) {
    spdlog::error("demo: {}", written.message());
    return 1;
  }
  // Their accuracy against the truth, over what the sensors saw in the last frame, in the world of
  // that instant (the simulator's own visibility, not the maps' last-seen layers): elsewhere a
  // moved obstacle's old place keeps what was last seen of it, as it should until it is seen
  // again. Camera cells within 10 cm of a solid obstacle are left out (the warp smears what stands
  // off the floor: the paper's planar assumption), as in the camera path's own accuracy bounds.
  if (last_view && (scores.empty() || scores.back().frame != last_view->frame)) {
    auto traced_end = sim::TracedScene::build(scene, last_view->t, last_view->body);
    if (traced_end) {
      MapScore score = score_maps(*traced_end, *grid, camera_rays, depth_rays, *last_view,
                                  camera_map, final_heights, kDepthFar);
      score.frame = last_view->frame;
      scores.push_back(score);
    }
  }
  // The worst frame: the largest height error, and the smallest IoU among the frames with
  // obstacle cells in view (at least 50: fewer make the ratio noise).
  double height_rmse = 0, obstacle_iou = 1, height_coverage = 1, camera_coverage = 1;
  std::size_t height_cells = 0, iou_frames = 0;
  nlohmann::json score_log = nlohmann::json::array();
  // And over all scored frames together, as the paths' own bounds are stated (over a walk).
  double pooled_sq = 0;
  std::size_t pooled_cells = 0, pooled_common = 0, pooled_union = 0;
  for (const MapScore& m : scores) {
    pooled_sq += m.height_sq_sum;
    pooled_cells += m.height_cells;
    pooled_common += m.obstacle_common;
    pooled_union += m.obstacle_cells;
    height_rmse = std::max(height_rmse, m.height_rmse);
    height_cells += m.height_cells;
    height_coverage = std::min(height_coverage, m.height_coverage);
    camera_coverage = std::min(camera_coverage, m.camera_coverage);
    if (m.obstacle_cells >= 50) {
      obstacle_iou = std::min(obstacle_iou, m.obstacle_iou);
      ++iou_frames;
    }
    score_log.push_back({{"frame", m.frame},
                         {"height_rmse_m", m.height_rmse},
                         {"height_cells", m.height_cells},
                         {"height_coverage", m.height_coverage},
                         {"camera_cells", m.camera_cells},
                         {"camera_coverage", m.camera_coverage},
                         {"obstacle_cells", m.obstacle_cells},
                         {"camera_obstacle_iou", m.obstacle_iou}});
  }
  const double pooled_height_rmse = pooled_cells ? std::sqrt(pooled_sq / double(pooled_cells)) : 0;
  const double pooled_iou = pooled_union ? double(pooled_common) / double(pooled_union) : 1.0;
  const double steps_done = static_cast<double>(std::max<std::size_t>(totals.replans, 1));
  nlohmann::json report{
      {"scene", scene.name},
      {"robot", robot->name},
      {"seed", o.seed},
      {"device", map_builder.label()},
      {"reached", reached},
      {"stop_reason", reached ? "" : stop_reason},
      {"steps", totals.steps},
      {"replans", totals.replans},
      {"replans_with_reuse", totals.reused},
      {"no_plan", totals.no_plan},
      {"replans_on_smaller_margins", totals.relaxed},
      {"deadline_overruns", totals.overruns},
      {"min_clearance_m", totals.min_clearance},
      {"collisions", totals.collisions},
      {"stance_error_mm_mean", totals.stance_error_mm / steps_done},
      {"height_rmse_m", height_rmse},
      {"height_cells", height_cells},
      {"height_coverage", height_coverage},
      {"camera_obstacle_iou", obstacle_iou},
      {"camera_iou_frames", iou_frames},
      {"height_rmse_all_frames_m", pooled_height_rmse},
      {"camera_obstacle_iou_all_frames", pooled_iou},
      {"camera_coverage", camera_coverage},
      {"map_scores", score_log},
      {"ms_per_step",
       {{"total", 1000 * totals.t.total / std::max<double>(1.0, double(totals.steps))},
        {"render", 1000 * totals.t.render / steps_done},
        {"localize", 1000 * totals.t.localize / steps_done},
        {"device", 1000 * totals.t.device / steps_done},
        {"plan", 1000 * totals.t.plan / steps_done}}},
      {"bytes_up_per_step", map_builder.traffic().bytes_up / steps_done},
      {"bytes_down_per_step", map_builder.traffic().bytes_down / steps_done},
      {"wall_s", wall_s},
      {"log", log}};
  std::ofstream(fs::path(o.out) / "footsteps.json") << report.dump(2) << "\n";
  {
    std::ofstream md(fs::path(o.out) / "report.md");
    md << std::fixed << std::setprecision(1);
    // The loop's own rate: a step's stages without the simulator's rendering.
    const double loop_ms =
        1000 * (totals.t.localize + totals.t.device + totals.t.plan) / steps_done;
    md << "# stepmap demo: " << scene.name << ", " << robot->name << ", seed " << o.seed << "\n\n"
       << (reached ? "Reached the goal" : "Stopped: " + stop_reason) << " after " << totals.steps
       << " steps (" << wall_s << " s on " << map_builder.label() << ").\n\n"
       << "| figure | value |\n|---|---|\n"
       << "| replans (at every stance change) | " << totals.replans << " |\n"
       << "| replans reusing the previous plan | " << totals.reused << " |\n"
       << "| no plan | " << totals.no_plan << " |\n"
       << "| replans on smaller obstacle margins (boxed in) | " << totals.relaxed << " |\n"
       << "| deadline overruns (> " << 1000 * planner_options.deadline_s << " ms + 1 ms) | "
       << totals.overruns << " |\n"
       << "| closest sole to an obstacle (truth) | " << 1000 * totals.min_clearance << " mm |\n"
       << "| soles on an obstacle (truth) | " << totals.collisions << " |\n"
       << "| stance from mocap + encoders, mean error | " << totals.stance_error_mm / steps_done
       << " mm |\n"
       << "| height map RMSE against the truth, worst of " << scores.size()
       << " frames (every fifth and the last, over what the depth sensor saw) | "
       << 1000 * height_rmse << " mm (" << 100 * height_coverage << " % or more observed) |\n"
       << "| the same over all scored frames together: height RMSE, camera obstacles IoU | "
       << 1000 * pooled_height_rmse << " mm, " << std::setprecision(3) << pooled_iou
       << std::setprecision(1) << " |\n"
       << "| camera obstacles IoU against the truth, worst of " << iou_frames
       << " frames with obstacles in view (10 cm from solids left out) | " << obstacle_iou << " ("
       << 100 * camera_coverage << " % or more mapped) |\n"
       << "| render (simulator) per step | " << 1000 * totals.t.render / steps_done << " ms |\n"
       << "| mocap fit and chain per step | " << 1000 * totals.t.localize / steps_done << " ms |\n"
       << "| camera + depth paths with readback (" << map_builder.label() << ") | "
       << 1000 * totals.t.device / steps_done << " ms |\n"
       << "| planning per step | " << 1000 * totals.t.plan / steps_done << " ms |\n"
       << "| frames per second of the loop (localize, maps, plan; rendering left out) | "
       << 1000 / std::max(loop_ms, 1e-3) << " |\n"
       << "| bytes up / down per step | " << map_builder.traffic().bytes_up / steps_done << " / "
       << map_builder.traffic().bytes_down / steps_done << " |\n\n"
       << "Keyframes (the floor as the robot knows it: mosaic, camera obstacles red, depth "
          "obstacles blue, plan yellow, steps taken white, goal magenta):\n\n";
    std::vector<std::string> keyframes;
    for (const auto& entry : fs::directory_iterator(o.out)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("step_", 0) == 0) keyframes.push_back(name);
    }
    std::sort(keyframes.begin(), keyframes.end());
    for (const std::string& name : keyframes) md << "![" << name << "](" << name << ")\n";
  }
  if (!o.quiet)
    std::printf(
        "demo %s (seed %llu): %s after %zu steps; %zu replans (%zu reusing), %zu overruns; closest "
        "sole %.0f mm, %zu collisions; heights %.1f mm RMSE, camera obstacles IoU %.3f; %.1f s\n"
        "wrote %s\n",
        scene.name.c_str(), static_cast<unsigned long long>(o.seed),
        reached ? "reached the goal" : ("stopped: " + stop_reason).c_str(), totals.steps,
        totals.replans, totals.reused, totals.overruns, 1000 * totals.min_clearance,
        totals.collisions, 1000 * height_rmse, obstacle_iou, wall_s, o.out.c_str());
  if (o.validate && map_builder.validation_errors() > 0) {
    spdlog::error("demo: {} validation errors", map_builder.validation_errors());
    return 1;
  }
  return reached && totals.collisions == 0 ? 0 : 2;
}

}  // namespace stepmap::apps
