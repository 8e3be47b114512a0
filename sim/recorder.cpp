#include "stepmap/sim/recorder.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/mocap_sim.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/walk.h"

namespace stepmap::sim {

namespace {

namespace fs = std::filesystem;
constexpr double kSensorRate = 15.0;  // Hz, every head sensor

std::string frame_name(std::uint32_t k, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%06u.%s", k, ext);
  return name;
}

Status write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) return make_error(path.string() + ": cannot write");
  out << text;
  return out ? ok_status() : Status(make_error(path.string() + ": write failed"));
}

Status write_mask_png(const fs::path& path, std::uint32_t w, std::uint32_t h,
                      const std::vector<std::uint8_t>& mask) {
  ImageRGB8 image(w, h);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    image.pixels[3 * i] = image.pixels[3 * i + 1] = image.pixels[3 * i + 2] = mask[i] ? 255 : 0;
  }
  return write_png(path.string(), image);
}

struct Rig {
  std::string name, kind;
  CameraModel camera;
  Pose T_head_sensor;
  double clock_offset_s;  // sensor stamp = true time + this
  double phase_s;         // first frame's true time
  MocapBody body;
  bool fixed = false;  // on the ceiling rather than the head
  Pose T_world_fixed = Pose::Identity();
};

}  // namespace

Result<SimulationSummary> write_simulation(const SimulationOptions& o) {
  if (o.out.empty()) return make_error("sim: no output folder");
  auto scene_result = load_scene(o.scene);
  if (!scene_result) return scene_result.error();
  const Scene scene = std::move(*scene_result);
  // Paper 001's overhead scene is NAO's; the others HRP-2's, unless the caller says otherwise.
  auto robot = load_robot(o.robot.empty() ? (scene.overhead ? "nao" : "hrp2") : o.robot);
  if (!robot) return robot.error();
  auto walk = ScriptedWalk::plan(scene, *robot, walk_parameters_for(*robot));
  if (!walk) return walk.error();

  if (o.depth_size != "640x480" && o.depth_size != "1280x720") {
    return make_error("sim: depth size '" + o.depth_size + "' (640x480 or 1280x720)");
  }
  const bool hd_depth = o.depth_size == "1280x720";
  const fs::path root(o.out);
  std::error_code ec;
  fs::create_directories(root / "truth", ec);
  if (ec) return make_error(o.out + ": cannot create the recording folder: " + ec.message());

  double duration =
      o.duration_s > 0 ? o.duration_s : (o.frames > 0 ? o.frames / kSensorRate : walk->duration());
  duration = std::max(duration, 1.0 / kSensorRate);

  // The head's sensors, each on its own marker body rigidly fixed to the head (body frame = head
  // frame), and the sensors' clocks, each off the true time by its own offset.
  // Pitched 60 degrees down, the sensors see the floor ahead and, at the bottom of the image,
  // the robot's own feet. Offsets scale with the head (in front of its face).
  const double pitch = 60.0 * std::numbers::pi / 180.0;
  const double head_scale = robot->chain.head_size.x() / 0.18;
  // clang-format off
  std::vector<Rig> rigs{
      {"head_camera", "camera", head_camera_model(), head_sensor_pose(head_scale * Eigen::Vector3d(0.10, 0.03, 0.02), pitch), -0.0113, 0.0, {}},
      {"tof", "tof", swissranger_sr2(), head_sensor_pose(head_scale * Eigen::Vector3d(0.10, -0.04, 0.02), pitch), 0.0047, 0.5 / kSensorRate, {}},
      {"depth", "depth", depth_camera_model(hd_depth), head_sensor_pose(head_scale * Eigen::Vector3d(0.11, 0.0, 0.07), pitch - 0.1), -0.0021, 0.25 / kSensorRate, {}}};
  // clang-format on
  if (scene.overhead) {
    // Paper 001: a colour and a depth camera on the ceiling, looking straight down, image x
    // along the camera's yaw; nothing rides on the robot's head but its markers.
    const Pose T = overhead_camera_pose(*scene.overhead);
    const Pose T_depth = overhead_depth_pose(T);
    rigs = {{"overhead",
             "camera",
             overhead_camera_model(),
             Pose::Identity(),
             -0.0071,
             0.0,
             {},
             true,
             T},
            {"overhead_depth",
             "depth",
             depth_camera_model(hd_depth),
             Pose::Identity(),
             -0.0071,
             0.0,
             {},
             true,
             T_depth}};
  }
  const double body_yaw[3] = {0.0, 2.1, 4.2};
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    if (rigs[r].fixed) continue;
    MocapBody b = marker_tree(rigs[r].name + "_body", rigs[r].name, 0.12);
    for (auto& m : b.markers_in_body)
      m = Eigen::AngleAxisd(body_yaw[r], Eigen::Vector3d::UnitZ()) * m;
    b.sensor = rigs[r].name;
    b.T_body_sensor = rigs[r].T_head_sensor;
    rigs[r].body = std::move(b);
  }

  // Mocap: the rigs, the objects that carry a body, the goal.
  std::vector<TrackedBody> tracked;
  const ScriptedWalk& w = *walk;
  for (const Rig& r : rigs) {
    if (!r.fixed)
      tracked.push_back({r.body, [&w](double t) {
                           return w.head_at(t);
                         }});
  }
  for (const SceneObject& object : scene.objects) {
    if (object.body.empty()) continue;
    double top = 0;
    for (const Primitive& p : object.parts) top = std::max(top, p.centre.z() + p.size.z());
    MocapBody b = marker_tree(object.body, object.body, top + 0.05);
    const SceneObject* obj = &object;
    tracked.push_back({b, [obj](double t) {
                         return object_transform(*obj, t);
                       }});
  }
  if (scene.goal) {
    const Scene* s = &scene;
    tracked.push_back({marker_tree("goal", "goal", 0.3), [s](double t) {
                         const Keyframe k =
                             s->goal_path.empty() ? *s->goal : path_at(s->goal_path, t);
                         Pose p = Pose::Identity();
                         p.linear() =
                             Eigen::AngleAxisd(k.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
                         p.translation() = Eigen::Vector3d(k.x, k.y, 0);
                         return p;
                       }});
  }
  MocapSimOptions mocap_options;
  mocap_options.seed = o.seed;
  const MocapTrial trial = simulate_mocap(tracked, duration + 0.1, mocap_options);
  STEPMAP_TRY(write_trc((root / "mocap.trc").string(), trial));
  std::vector<MocapBody> bodies;
  for (const TrackedBody& t : tracked) bodies.push_back(t.body);
  STEPMAP_TRY(write_bodies((root / "bodies.yaml").string(), bodies));

  std::vector<SensorEntry> sensors;
  for (const Rig& r : rigs)
    sensors.push_back({r.name, r.kind, r.name + ".yaml", r.fixed ? "" : r.body.name});
  STEPMAP_TRY(write_sensors((root / "sensors.yaml").string(), sensors));
  for (const Rig& r : rigs) {
    CameraCalibration c;
    c.camera = r.camera;
    if (r.fixed) c.T_world_cam = r.T_world_fixed;  // a fixed camera's floor pose
    if (r.kind == "depth") c.depth_scale = DepthOptions{}.counts_per_metre;
    STEPMAP_TRY(write_calibration((root / (r.name + ".yaml")).string(), c));
  }

  // The robot's hidden compliance (sim/walk.h): joint deflections under load that the body has
  // but its encoders do not report.
  const std::vector<std::string> joints = joint_names();
  auto body_at = [&](double t) -> Result<std::vector<OrientedBox>> {
    auto l = w.leg_angles_at(t, true);
    auto r = w.leg_angles_at(t, false);
    if (!l) return l.error();
    if (!r) return r.error();
    return robot_body_boxes(*robot, w.pelvis_at(t), *l, *r);
  };

  // Truth maps and seen-cell masks share one grid over the scene's area.
  auto grid = grid_from_extent(-scene.area_x / 2, -scene.area_y / 2, scene.area_x, scene.area_y,
                               o.truth_resolution);
  if (!grid) return grid.error();

  // Frames.
  SimulationSummary summary;
  summary.duration_s = duration;
  summary.mocap_frames = trial.frame_count();
  // The overhead camera sees the head markers a few pixels across: 2x2 rays per pixel give
  // their edges the partial pixels a real sensor integrates.
  const CameraRays camera_rays = make_camera_rays(rigs[0].camera, scene.overhead ? 2 : 1);
  const CameraRays tof_rays = make_camera_rays(swissranger_sr2(), 2);
  const CameraRays depth_rays = make_camera_rays(depth_camera_model(hd_depth), 1);
  const DepthOptions depth_options_base;
  nlohmann::json clocks;
  clocks["mocap_latency_s"] = mocap_options.latency_s;
  for (const Rig& r : rigs) {
    clocks["sensors"][r.name] = {
        {"clock_offset_s", r.clock_offset_s},
        {"sensor_to_mocap_offset_s", mocap_options.latency_s - r.clock_offset_s},
        {"rate_hz", kSensorRate}};
  }
  TofOptions tof_options;
  tof_options.pattern_seed = o.seed * 7919 + 7;
  // The depth sensors' footprints are scored against the scene's tops at each frame's time (a
  // static scene's once).
  bool scene_moves = false;
  for (const SceneObject& object : scene.objects) scene_moves = scene_moves || !object.path.empty();
  std::optional<HeightMap> static_top;
  if (!scene_moves) {
    auto traced_start = TracedScene::build(scene, 0.0);
    if (!traced_start) return traced_start.error();
    static_top = truth_height_map(*traced_start, *grid, 3);
  }
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    const Rig& rig = rigs[r];
    fs::create_directories(root / rig.name, ec);
    if (rig.kind == "tof") fs::create_directories(root / "truth" / rig.name, ec);
    std::vector<FrameEntry> frames;
    std::vector<StampedPoseEntry> truth_poses;
    std::vector<std::uint8_t> footprint(grid->cell_count(), 0);
    auto add_footprint = [&](const TracedScene& traced, const CameraRays& rays, const Pose& T,
                             double max_range) {
      std::optional<HeightMap> moving_top;
      if (!static_top) moving_top = truth_height_map(traced, *grid, 3);
      const auto seen =
          seen_top_cells(traced, rays, T, static_top ? *static_top : *moving_top, max_range);
      for (std::size_t c = 0; c < seen.size(); ++c) footprint[c] |= seen[c];
    };
    for (std::uint32_t k = 0;; ++k) {
      const double t = rig.phase_s + k / kSensorRate;
      if (t >= duration - 1e-9) break;
      auto body = body_at(t);
      if (!body) {
        return make_error("sim: the robot's legs at t = " + std::to_string(t) +
                          " s: " + body.message());
      }
      auto traced = TracedScene::build(scene, t, *body);
      if (!traced) return traced.error();
      const Pose T_world_sensor = rig.fixed ? rig.T_world_fixed : w.head_at(t) * rig.T_head_sensor;
      const double stamp = t + rig.clock_offset_s;
      truth_poses.push_back({stamp, T_world_sensor});
      const std::uint64_t frame_seed = o.seed * 1000003 + r;
      if (rig.kind == "camera") {
        ColourOptions options;
        options.seed = frame_seed;
        options.frame = k;
        const std::string file = frame_name(k, "png");
        STEPMAP_TRY(write_png((root / rig.name / file).string(),
                              render_colour(*traced, camera_rays, T_world_sensor, options)));
        frames.push_back({k, stamp, {file}});
        ++summary.camera_frames;
        // Which floor cells this frame saw (PNG row 0 = the highest y, as map images).
        const auto seen = seen_floor_cells(*traced, camera_rays, T_world_sensor, *grid);
        std::vector<std::uint8_t> flipped(seen.size());
        for (std::uint32_t j = 0; j < grid->height; ++j) {
          std::copy_n(
              seen.begin() + static_cast<std::ptrdiff_t>(std::size_t{j} * grid->width), grid->width,
              flipped.begin() +
                  static_cast<std::ptrdiff_t>(std::size_t{grid->height - 1 - j} * grid->width));
        }
        fs::create_directories(root / "truth" / rig.name, ec);
        STEPMAP_TRY(write_mask_png(root / "truth" / rig.name / ("seen_" + file), grid->width,
                                   grid->height, flipped));
      } else if (rig.kind == "tof") {
        tof_options.seed = frame_seed;
        tof_options.frame = k;
        const TofFrame f = render_tof(*traced, tof_rays, T_world_sensor, tof_options);
        const std::string range = frame_name(k, "tiff"), amplitude = frame_name(k, "png");
        STEPMAP_TRY(write_depth_tiff((root / rig.name / range).string(), f.range));
        DepthImage amp(rig.camera.width, rig.camera.height);
        for (std::size_t i = 0; i < f.amplitude.size(); ++i)
          amp.metres[i] = f.amplitude[i] == 0 ? NAN : static_cast<float>(f.amplitude[i]);
        STEPMAP_TRY(write_depth_png16((root / rig.name / amplitude).string(), amp, 1.0));
        STEPMAP_TRY(write_mask_png(root / "truth" / rig.name / ("mixed_" + frame_name(k, "png")),
                                   rig.camera.width, rig.camera.height, f.mixed));
        STEPMAP_TRY(write_depth_tiff(
            (root / "truth" / rig.name / ("range_" + frame_name(k, "tiff"))).string(),
            f.true_range));
        if (k == 0) {
          DepthImage offsets(rig.camera.width, rig.camera.height);
          offsets.metres = f.offsets;
          STEPMAP_TRY(
              write_depth_tiff((root / "truth" / rig.name / "offsets.tiff").string(), offsets));
        }
        frames.push_back({k, stamp, {range, amplitude}});
        ++summary.tof_frames;
        add_footprint(*traced, tof_rays, T_world_sensor, tof_options.wrap_range);
        STEPMAP_TRY(write_mask_png(root / "truth" / rig.name / ("robot_" + frame_name(k, "png")),
                                   rig.camera.width, rig.camera.height,
                                   robot_pixels(*traced, tof_rays, T_world_sensor)));
      } else {
        DepthOptions options = depth_options_base;
        options.seed = frame_seed;
        options.frame = k;
        const std::string file = frame_name(k, "png");
        STEPMAP_TRY(write_depth_png16((root / rig.name / file).string(),
                                      render_z_depth(*traced, depth_rays, T_world_sensor, options),
                                      options.counts_per_metre));
        frames.push_back({k, stamp, {file}});
        ++summary.depth_frames;
        add_footprint(*traced, depth_rays, T_world_sensor, options.max_range);
        fs::create_directories(root / "truth" / rig.name, ec);
        STEPMAP_TRY(write_mask_png(root / "truth" / rig.name / ("robot_" + file), rig.camera.width,
                                   rig.camera.height,
                                   robot_pixels(*traced, depth_rays, T_world_sensor)));
      }
    }
    const std::vector<std::string> columns = rig.kind == "tof"
                                                 ? std::vector<std::string>{"range", "amplitude"}
                                                 : std::vector<std::string>{"file"};
    STEPMAP_TRY(write_frames_csv((root / rig.name / "frames.csv").string(), frames, columns));
    if (rig.kind != "camera") {
      // Row 0 = the highest y, as map images.
      std::vector<std::uint8_t> flipped(footprint.size());
      for (std::uint32_t j = 0; j < grid->height; ++j) {
        std::copy_n(footprint.begin() + static_cast<std::ptrdiff_t>(std::size_t{j} * grid->width),
                    grid->width,
                    flipped.begin() + static_cast<std::ptrdiff_t>(
                                          std::size_t{grid->height - 1 - j} * grid->width));
      }
      fs::create_directories(root / "truth" / rig.name, ec);
      STEPMAP_TRY(write_mask_png(root / "truth" / rig.name / "footprint.png", grid->width,
                                 grid->height, flipped));
    }
    STEPMAP_TRY(write_tum_trajectory((root / "truth" / (rig.name + ".txt")).string(), truth_poses));
  }

  // The robot's own account (support foot at the camera's rate) and its feet's true poses.
  // robot.csv at 50 Hz on the true clock (the robot's controller clock is the reference).
  RobotLog log;
  log.joint_names = joints;
  std::vector<StampedPoseEntry> left, right;
  constexpr double kRobotRate = 50.0;
  for (std::uint32_t n = 0; n / kRobotRate <= duration + 1e-9; ++n) {
    const double t = n / kRobotRate;
    RobotState state{t, w.left_support_at(t), {}};
    auto legs = leg_readings(w, t, o.seed, state.left_support);
    if (!legs)
      return make_error("sim: the robot's legs at t = " + std::to_string(t) + " s do not reach");
    for (const LegAngles& leg : legs->encoders)
      state.joints.insert(state.joints.end(), leg.begin(), leg.end());
    log.states.push_back(std::move(state));
    left.push_back({t, w.foot_at(t, true)});
    right.push_back({t, w.foot_at(t, false)});
  }
  STEPMAP_TRY(write_robot_csv((root / "robot.csv").string(), log));
  std::vector<StampedPoseEntry> heads;
  for (const auto& state : log.states) heads.push_back({state.t, w.head_at(state.t)});
  STEPMAP_TRY(write_tum_trajectory((root / "truth" / "head.txt").string(), heads));
  STEPMAP_TRY(write_tum_trajectory((root / "truth" / "left_foot.txt").string(), left));
  STEPMAP_TRY(write_tum_trajectory((root / "truth" / "right_foot.txt").string(), right));

  // Maps and objects at t = 0 over the scene's area.
  auto traced0 = TracedScene::build(scene, 0.0);
  if (!traced0) return traced0.error();
  STEPMAP_TRY(write_height_map((root / "truth" / "height.yaml").string(),
                               truth_height_map(*traced0, *grid, 3)));
  const FloorTruth floor = truth_floor(*traced0, *grid, 3);
  for (const auto& [name, layer] :
       {std::pair{"floor_patches", &floor.patch}, std::pair{"floor_solid", &floor.solid}}) {
    OccupancyGrid occupancy = OccupancyGrid::filled(*grid, kOccFree);
    for (std::size_t i = 0; i < layer->size(); ++i)
      occupancy.cells[i] = (*layer)[i] ? kOccOccupied : kOccFree;
    STEPMAP_TRY(
        write_occupancy_map((root / "truth" / (std::string(name) + ".yaml")).string(), occupancy));
  }
  nlohmann::json objects = nlohmann::json::array();
  for (const SceneObject& object : scene.objects) {
    nlohmann::json j{{"name", object.name},
                     {"planar", object.planar()},
                     {"x", object.x},
                     {"y", object.y},
                     {"yaw", object.yaw},
                     {"colour", object.colour},
                     {"moving", !object.path.empty()}};
    if (!object.path.empty()) {
      nlohmann::json path = nlohmann::json::array();
      for (const Keyframe& k : object.path) path.push_back({k.t, k.x, k.y, k.yaw});
      j["path"] = path;  // [t, x, y, yaw]: the pose at any time
    }
    if (object.planar()) {
      // A rectangle's blob moments: centroid, area, axes (the side lengths) and orientation.
      const Eigen::Vector3d s = object.parts[0].size;
      const bool x_major = s.x() >= s.y();
      j["area"] = s.x() * s.y();
      j["major_axis"] = std::max(s.x(), s.y());
      j["minor_axis"] = std::min(s.x(), s.y());
      j["orientation"] =
          std::remainder(object.yaw + (x_major ? 0 : std::numbers::pi / 2), std::numbers::pi);
    }
    nlohmann::json parts = nlohmann::json::array();
    for (const Primitive& p : object.parts) {
      parts.push_back({{"kind", p.kind == PrimitiveKind::kBox
                                    ? "box"
                                    : (p.kind == PrimitiveKind::kCylinder ? "cylinder" : "sphere")},
                       {"centre", {p.centre.x(), p.centre.y(), p.centre.z()}},
                       {"size", {p.size.x(), p.size.y(), p.size.z()}}});
    }
    j["parts"] = parts;
    objects.push_back(j);
  }
  STEPMAP_TRY(write_text(root / "truth" / "objects.json", objects.dump(2) + "\n"));
  STEPMAP_TRY(write_text(root / "truth" / "clocks.json", clocks.dump(2) + "\n"));
  nlohmann::json hidden;
  for (const bool left_support : {true, false}) {
    const auto compliance = hidden_compliance(o.seed, left_support);
    for (std::size_t j = 0; j < joints.size(); ++j)
      hidden[left_support ? "left_support" : "right_support"][joints[j]] = compliance[j];
  }
  STEPMAP_TRY(write_text(root / "truth" / "compliance.json", hidden.dump(2) + "\n"));
  nlohmann::json info{{"scene", scene.name},
                      {"robot", robot->name},
                      {"seed", o.seed},
                      {"duration_s", duration},
                      {"truth_grid",
                       {{"x0", grid->x0},
                        {"y0", grid->y0},
                        {"resolution", grid->resolution},
                        {"width", grid->width},
                        {"height", grid->height}}}};
  STEPMAP_TRY(write_text(root / "truth" / "info.json", info.dump(2) + "\n"));
  return summary;
}

}  // namespace stepmap::sim
