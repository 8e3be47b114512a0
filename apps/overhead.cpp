#include "apps/overhead.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "calib/camera_calibration.h"
#include "calib/chessboard.h"
#include "core/calibration_file.h"
#include "core/colour_classes.h"
#include "core/depth_image.h"
#include "core/depth_rays.h"
#include "core/grid_spec.h"
#include "core/image_io.h"
#include "core/occupancy_grid.h"
#include "core/recording.h"
#include "core/robot_body.h"
#include "core/robot_model.h"
#include "localize/overhead.h"
#include "mapping/map_builder.h"
#include "sim/calibration_target.h"
#include "sim/overhead_trials.h"
#include "sim/scene.h"
#include "sim/sensors.h"

namespace stepmap::apps {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

nlohmann::json pose_json(const Pose& p) {
  const Eigen::Vector3d t = p.translation();
  return {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}, {"theta", yaw_of(p)}};
}

Pose rot(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t = {0, 0, 0}) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

Result<localize::OverheadCamera> calibrate_overhead(const CameraModel& truth_camera,
                                                    const Pose& truth_T_world_cam, int count) {
  const sim::Checkerboard target = sim::paper001_board();
  const calib::BoardSpec board{target.inner_cols, target.inner_rows, target.square_m};
  const Eigen::Vector3d centre(0.5 * (board.cols - 1) * board.square_m,
                               0.5 * (board.rows - 1) * board.square_m, 0);
  std::vector<calib::BoardView> views;
  for (int k = 0; k < count; ++k) {
    const double d = 1.3 + 1.0 * (k % 4) / 3.0;
    const Eigen::Vector3d at(0.25 * d * std::sin(1.9 * k), 0.18 * d * std::cos(1.3 * k), d);
    Pose T_cam_board = Pose::Identity();
    T_cam_board.translation() = at;
    T_cam_board = T_cam_board * rot(0.45 * std::sin(0.7 * k + 0.3), Eigen::Vector3d::UnitX()) *
                  rot(0.40 * std::cos(1.1 * k), Eigen::Vector3d::UnitY()) *
                  rot(0.5 * std::sin(2.3 * k), Eigen::Vector3d::UnitZ());
    T_cam_board.translation() -= T_cam_board.linear() * centre;
    sim::TargetRenderOptions render;
    render.noise_sigma = 2.0;
    render.seed = 700 + static_cast<std::uint64_t>(k);
    const ImageRGB8 image = sim::render_checkerboard(target, truth_camera, T_cam_board, render);
    auto corners = calib::detect_corners(image, board);
    if (!corners) continue;  // reported through the count below
    views.push_back({"view " + std::to_string(k), std::move(*corners)});
  }
  calib::IntrinsicsOptions intrinsics_options;
  intrinsics_options.min_views = 8;
  auto intrinsics = calib::calibrate_intrinsics(views, truth_camera.width, truth_camera.height,
                                                board, intrinsics_options);
  if (!intrinsics) return intrinsics.error();
  const CameraModel camera = intrinsics->calibration.camera;
  // The board face up on the floor near the camera's nadir.
  Pose T_world_board = rot(0.3, Eigen::Vector3d::UnitZ(),
                           Eigen::Vector3d(truth_T_world_cam.translation().x() + 0.1,
                                           truth_T_world_cam.translation().y() - 0.05, 0)) *
                       rot(std::numbers::pi, Eigen::Vector3d::UnitX());
  T_world_board.translation() -= T_world_board.linear() * centre;
  std::vector<calib::FloorBoardView> floor_views;
  for (std::uint64_t frame = 0; frame < 4; ++frame) {
    sim::TargetRenderOptions render;
    render.noise_sigma = 2.0;
    render.seed = 800 + frame;
    const ImageRGB8 image = sim::render_checkerboard(
        target, truth_camera, truth_T_world_cam.inverse() * T_world_board, render);
    auto corners = calib::detect_corners(image, board);
    if (!corners) return make_error("overhead calibration: the floor board: " + corners.message());
    floor_views.push_back({std::move(*corners), T_world_board});
  }
  auto floor = calib::floor_pose(camera, board, floor_views);
  if (!floor) return floor.error();
  spdlog::info(
      "overhead camera: Zhang over {} of {} views ({:.3f} px rms), floor pose {:.2f} mm "
      "and {:.3f} deg from the truth",
      views.size(), count, intrinsics->calibration.rms_px,
      1000 * (floor->T_world_cam.translation() - truth_T_world_cam.translation()).norm(),
      Eigen::AngleAxisd(floor->T_world_cam.linear().transpose() * truth_T_world_cam.linear())
              .angle() /
          kDeg);
  return localize::OverheadCamera{camera, floor->T_world_cam};
}

}  // namespace

Result<localize::OverheadCamera> set_up_overhead_camera(const CameraModel& truth_camera,
                                                        const Pose& truth_T_world_cam,
                                                        bool use_truth) {
  if (use_truth) return localize::OverheadCamera{truth_camera, truth_T_world_cam};
  auto calibrated = calibrate_overhead(truth_camera, truth_T_world_cam, 12);
  if (!calibrated) return make_error("overhead calibration: " + calibrated.message());
  return calibrated;
}

Result<localize::FootCorrection> calibrate_compliance(
    const sim::Scene& scene, const RobotModel& robot, const localize::OverheadCamera& camera,
    const sim::CameraRays& rays, const Pose& truth_T_world_cam, std::uint64_t first_seed,
    std::uint32_t trials) {
  std::vector<localize::CorrectionSample> samples;
  for (std::uint32_t k = 0; k < 2 * trials; ++k) {
    const bool left = k < trials;
    auto trial = sim::overhead_trial(scene, robot, rays, truth_T_world_cam, first_seed + k, left);
    if (!trial)
      return make_error("calibration trial " + std::to_string(first_seed + k) + ": " +
                        trial.message());
    auto e = localize::localize_stance(trial->image, camera, robot.chain, trial->encoders, left);
    if (!e) {
      spdlog::warn("calibration trial {} skipped: {}", first_seed + k, e.message());
      continue;
    }
    samples.push_back({left, e->T_world_head, e->feet, {trial->left_foot, trial->right_foot}});
  }
  return localize::fit_foot_correction(samples);
}

namespace {

struct TrialError {
  double foot_mm = 0;      // mean over both feet of the position error
  double support_mm = 0;   // the support foot's
  double swing_mm = 0;     // the other foot's
  double heading_deg = 0;  // |head heading error|
};

TrialError score(const localize::StanceEstimate& e, const sim::OverheadTrial& t) {
  TrialError s;
  const double l = (e.feet.left.translation() - t.left_foot.translation()).head<2>().norm();
  const double r = (e.feet.right.translation() - t.right_foot.translation()).head<2>().norm();
  s.foot_mm = 500 * (l + r);
  s.support_mm = 1000 * (t.left_support ? l : r);
  s.swing_mm = 1000 * (t.left_support ? r : l);
  s.heading_deg = std::abs(std::remainder(yaw_of(e.T_world_head) - yaw_of(t.T_world_head),
                                          2 * std::numbers::pi)) /
                  kDeg;
  return s;
}

struct MeanSd {
  double mean = 0, sd = 0;
};
MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x / static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

}  // namespace

Result<OccupancyGrid> overhead_obstacle_map(const DepthImage& depth,
                                            const CameraCalibration& calibration,
                                            const GridSpec& grid, std::span<const BodyBox> body,
                                            double min_height) {
  if (!calibration.T_world_cam)
    return make_error("the depth camera's calibration has no floor pose (T_world_cam)");
  if (depth.width != calibration.camera.width || depth.height != calibration.camera.height)
    return make_error("the depth image's size differs from its calibration's");
  // One frame through the depth path's reference backend: the highest point per cell, no merge
  // with earlier frames and no median (a builder for this frame alone).
  mapping::MapSettings settings;
  settings.grid = grid;
  mapping::RangeSensor range;
  range.camera = calibration.camera;
  range.near = 0.3f;
  range.far = 8.0f;
  range.filters.flying_jump = 0.05f;
  range.filters.body_margin = 0.03f;
  settings.ranges = {range};
  settings.median_radius = settings.median_min_known = 0;
  auto builder = mapping::create_map_builder("reference", settings);
  if (!builder) return builder.error();
  const mapping::RangeInput input{0, depth.metres, *calibration.T_world_cam};
  mapping::MapFrame frame;
  frame.body = body;
  frame.ranges = {&input, 1};
  mapping::MapRequest want;
  want.heights = true;
  STEPMAP_TRY((*builder)->update(frame, want));
  const PointFilters& filters = range.filters;
  OccupancyGrid map = OccupancyGrid::filled(grid, kOccUnknown);
  const std::vector<float>& heights = (*builder)->outputs().heights.height;
  for (std::size_t c = 0; c < heights.size(); ++c) {
    if (std::isnan(heights[c])) continue;
    map.cells[c] = heights[c] > min_height ? kOccOccupied : kOccFree;
  }
  // The robot hides the floor under and behind it from the camera. Cells unseen only because
  // the robot's own body stands between them and the camera are floor it stands or will stand
  // on, not walls: free.
  const Eigen::Vector3d eye = calibration.T_world_cam->translation();
  auto body_hides = [&](const Eigen::Vector3d& floor_point) {
    for (const BodyBox& b : body) {
      const Pose T_box_world = b.T_world_box.inverse();
      const Eigen::Vector3d p0 = T_box_world * floor_point, p1 = T_box_world * eye;
      const Eigen::Vector3d half = b.size / 2 + Eigen::Vector3d::Constant(filters.body_margin);
      // Slab test of the segment p0 -> p1 against the grown box.
      double lo = 0, hi = 1;
      for (int a = 0; a < 3 && lo <= hi; ++a) {
        const double d = p1[a] - p0[a];
        if (std::abs(d) < 1e-12) {
          if (std::abs(p0[a]) > half[a]) hi = -1;
          continue;
        }
        double t0 = (-half[a] - p0[a]) / d, t1 = (half[a] - p0[a]) / d;
        if (t0 > t1) std::swap(t0, t1);
        lo = std::max(lo, t0);
        hi = std::min(hi, t1);
      }
      if (lo <= hi) return true;
    }
    return false;
  };
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      std::int8_t& cell = map.cells[grid.index(i, j)];
      if (cell != kOccUnknown) continue;
      const Eigen::Vector3d centre(grid.x0 + (i + 0.5) * grid.resolution,
                                   grid.y0 + (j + 0.5) * grid.resolution, 0.0);
      if (body_hides(centre)) cell = kOccFree;
    }
  }
  return map;
}

int run_localize_overhead(const LocalizeOverheadOptions& o) {
  auto calibration = read_calibration(o.calib);
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return 1;
  }
  localize::OverheadCamera camera{calibration->camera, Pose::Identity()};
  std::optional<Pose> T_world_cam = calibration->T_world_cam;
  if (!o.floor.empty()) {
    auto floor = read_calibration(o.floor);
    if (!floor) {
      spdlog::error("{}", floor.message());
      return 1;
    }
    T_world_cam = floor->T_world_cam;
    if (!T_world_cam) {
      spdlog::error("{}: no floor pose (T_world_cam); run `stepmap calibrate floor`", o.floor);
      return 1;
    }
  }
  if (!T_world_cam) {
    spdlog::error(
        "{}: the calibration has no floor pose (T_world_cam); give --floor from "
        "`stepmap calibrate floor`",
        o.calib);
    return 1;
  }
  camera.T_world_cam = *T_world_cam;
  auto robot = load_robot(o.robot);
  if (!robot) {
    spdlog::error("{}", robot.message());
    return 1;
  }
  if (!o.support.empty() && o.support != "left" && o.support != "right") {
    spdlog::error("--support must be left or right, not '{}'", o.support);
    return 1;
  }
  std::array<LegAngles, 2> legs{};
  bool left_support = o.support != "right";
  if (!o.robot_log.empty()) {
    auto log = read_robot_csv(o.robot_log);
    if (!log) {
      spdlog::error("{}", log.message());
      return 1;
    }
    if (o.time < 0) {
      spdlog::error("--robot-log needs --time (the image's time on robot.csv's clock)");
      return 1;
    }
    auto sample = leg_angles_from_log(*log, o.time);
    if (!sample) {
      spdlog::error("{}: {}", o.robot_log, sample.message());
      return 1;
    }
    legs = sample->legs;
    if (o.support.empty()) left_support = sample->left_support;
  } else {
    auto standing = localize::standing_posture(robot->chain, robot->stance_width);
    if (!standing) {
      spdlog::error("{}", standing.message());
      return 1;
    }
    legs = *standing;
  }
  std::optional<localize::FootCorrection> correction;
  if (!o.correction.empty()) {
    auto c = localize::read_foot_correction(o.correction);
    if (!c) {
      spdlog::error("{}", c.message());
      return 1;
    }
    correction = *c;
  }
  auto image = read_image_rgb8(o.image);
  if (!image) {
    spdlog::error("{}", image.message());
    return 1;
  }
  localize::StanceOptions options;
  options.parallax = !o.no_parallax;
  options.correction = correction ? &*correction : nullptr;
  auto e = localize::localize_stance(*image, camera, robot->chain, legs, left_support, options);
  if (!e) {
    spdlog::error("{}: {}", o.image, e.message());
    return 1;
  }
  nlohmann::json out;
  out["head"] = pose_json(e->T_world_head);
  out["left_foot"] = pose_json(e->feet.left);
  out["right_foot"] = pose_json(e->feet.right);
  out["stance"] = left_support ? "left" : "right";
  out["head_height"] = e->head_height;
  out["posture"] = o.robot_log.empty() ? "standing" : "encoders";
  out["corrected"] = correction.has_value();
  nlohmann::json marks = nlohmann::json::array();
  for (std::size_t k = 0; k < 3; ++k) {
    marks.push_back({{"pixel", {e->sighting.pixel[k].x(), e->sighting.pixel[k].y()}},
                     {"floor", {e->sighting.floor[k].x(), e->sighting.floor[k].y()}}});
  }
  out["markers"] = marks;  // the chain's head_markers order: front, rear left, rear right
  out["layout_rms_m"] = e->sighting.layout_rms_m;

  // The world from above.
  std::vector<ColourClass> classes = localize::overhead_colour_classes();
  if (!o.classes.empty()) {
    auto read = read_colour_classes(o.classes);
    if (!read) {
      spdlog::error("{}", read.message());
      return 1;
    }
    classes = *read;
  }
  for (const ColourClass& c : classes) {
    if (c.name != "target" && c.name != "obstacle") continue;
    auto object = localize::locate_colour_object(*image, camera, c,
                                                 c.name == "target" ? o.target_height : 0.0);
    if (!object) {
      out[c.name] = nullptr;
      spdlog::warn("{}", object.message());
      continue;
    }
    out[c.name] = {{"x", object->floor.x()},
                   {"y", object->floor.y()},
                   {"pixels", object->pixels},
                   {"pixel", {object->pixel.x(), object->pixel.y()}}};
  }
  if (!o.depth.empty()) {
    if (o.depth_calib.empty()) {
      spdlog::error("--depth needs --depth-calib (the depth camera's calibration with its pose)");
      return 1;
    }
    auto depth_calibration = read_calibration(o.depth_calib);
    if (!depth_calibration) {
      spdlog::error("{}", depth_calibration.message());
      return 1;
    }
    if (!(depth_calibration->depth_scale > 0)) {
      spdlog::error("{}: no depth_scale (counts per metre)", o.depth_calib);
      return 1;
    }
    auto grid = parse_grid(o.grid);
    if (!grid) {
      spdlog::error("--grid: {}", grid.message());
      return 1;
    }
    auto depth = read_depth_png16(o.depth, depth_calibration->depth_scale);
    if (!depth) {
      spdlog::error("{}", depth.message());
      return 1;
    }
    // The robot's own body, where the localization puts it, is not an obstacle.
    const std::vector<BodyBox> body = robot_body_boxes(
        *robot, e->T_world_head * pelvis_to_head(robot->chain).inverse(), legs[0], legs[1]);
    auto map = overhead_obstacle_map(*depth, *depth_calibration, *grid, body, o.obstacle_height);
    if (!map) {
      spdlog::error("{}: {}", o.depth, map.message());
      return 1;
    }
    std::size_t occupied = 0, seen = 0;
    for (const std::int8_t c : map->cells) {
      occupied += c == kOccOccupied;
      seen += c != kOccUnknown;
    }
    out["obstacle_map"] = {
        {"occupied_cells", occupied}, {"seen_cells", seen}, {"resolution", grid->resolution}};
    if (!o.map_out.empty()) {
      if (auto w = write_occupancy_map(o.map_out, *map); !w) {
        spdlog::error("{}", w.message());
        return 1;
      }
      out["obstacle_map"]["file"] = o.map_out;
    }
  }
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

int run_eval_overhead(const EvalOverheadOptions& o) {
  if (o.trials == 0 || o.trials > 1000) {
    spdlog::error("--trials must be 1 .. 1000 per support foot");
    return 1;
  }
  if (o.calibration_seed < o.seed + 2 * o.trials && o.seed < o.calibration_seed + 2 * o.trials) {
    spdlog::error("the calibration seeds {} .. {} overlap the evaluated {} .. {}",
                  o.calibration_seed, o.calibration_seed + 2 * o.trials - 1, o.seed,
                  o.seed + 2 * o.trials - 1);
    return 1;
  }
  auto scene = sim::load_scene("overhead");
  auto robot = load_robot("nao");
  if (!scene || !robot || !scene->overhead) {
    spdlog::error("the embedded overhead scene or the nao preset is missing");
    return 1;
  }
  const CameraModel truth_camera = sim::overhead_camera_model();
  const Pose truth_T_world_cam = sim::overhead_camera_pose(*scene->overhead);
  auto set_up = set_up_overhead_camera(truth_camera, truth_T_world_cam, o.true_calibration);
  if (!set_up) {
    spdlog::error("{}", set_up.message());
    return 1;
  }
  const localize::OverheadCamera camera = *set_up;
  const sim::CameraRays rays = sim::make_camera_rays(truth_camera, 2);

  auto trial_at = [&](std::uint64_t seed, bool left) {
    return sim::overhead_trial(*scene, *robot, rays, truth_T_world_cam, seed, left);
  };
  // The compliance correction, from trials of other seeds with their truth.
  auto correction = calibrate_compliance(*scene, *robot, camera, rays, truth_T_world_cam,
                                         o.calibration_seed, o.trials);
  if (!correction) {
    spdlog::error("{}", correction.message());
    return 1;
  }
  if (!o.correction_out.empty()) {
    if (auto w = localize::write_foot_correction(o.correction_out, *correction); !w) {
      spdlog::error("{}", w.message());
      return 1;
    }
  }

  struct Variant {
    const char* name;
    bool parallax, corrected;
  };
  const Variant variants[] = {{"full (parallax + compliance correction)", true, true},
                              {"without the compliance correction", true, false},
                              {"without the parallax correction", false, true}};
  constexpr std::size_t kVariants = std::size(variants);
  // [variant][support] -> per-trial errors
  std::vector<TrialError> errors[kVariants][2];
  std::size_t refused = 0;
  nlohmann::json trials_json = nlohmann::json::array();
  for (std::uint32_t k = 0; k < 2 * o.trials; ++k) {
    const bool left = k < o.trials;
    const std::uint64_t seed = o.seed + k;
    auto trial = trial_at(seed, left);
    if (!trial) {
      spdlog::error("trial {}: {}", seed, trial.message());
      return 1;
    }
    nlohmann::json tj{{"seed", seed}, {"support", left ? "left" : "right"}, {"t", trial->t}};
    for (std::size_t v = 0; v < kVariants; ++v) {
      localize::StanceOptions options;
      options.parallax = variants[v].parallax;
      options.correction = variants[v].corrected ? &*correction : nullptr;
      auto e = localize::localize_stance(trial->image, camera, robot->chain, trial->encoders, left,
                                         options);
      if (!e) {
        spdlog::warn("trial {} ({}): {}", seed, variants[v].name, e.message());
        if (v == 0) ++refused;
        continue;
      }
      const TrialError s = score(*e, *trial);
      errors[v][left ? 0 : 1].push_back(s);
      tj[v == 0 ? "full" : (v == 1 ? "no_compliance" : "no_parallax")] = {
          {"foot_mm", s.foot_mm},
          {"support_mm", s.support_mm},
          {"swing_mm", s.swing_mm},
          {"heading_deg", s.heading_deg}};
    }
    trials_json.push_back(tj);
  }

  std::printf(
      "overhead localization, %u trials per support foot (seeds %llu..%llu; compliance "
      "correction from seeds %llu..%llu)%s\n",
      o.trials, static_cast<unsigned long long>(o.seed),
      static_cast<unsigned long long>(o.seed + 2 * o.trials - 1),
      static_cast<unsigned long long>(o.calibration_seed),
      static_cast<unsigned long long>(o.calibration_seed + 2 * o.trials - 1),
      o.true_calibration ? ", the simulator's camera calibration" : "");
  std::printf("foot position error [mm], mean +- sd over both feet; heading [deg]\n");
  std::printf("%-42s %-17s %-17s %-14s\n", "variant", "left support", "right support", "heading");
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t v = 0; v < kVariants; ++v) {
    MeanSd support[2], heading;
    std::vector<double> headings;
    nlohmann::json row{{"variant", variants[v].name}};
    for (std::size_t s = 0; s < 2; ++s) {
      std::vector<double> feet, support_foot, swing_foot;
      for (const TrialError& e : errors[v][s]) {
        feet.push_back(e.foot_mm);
        support_foot.push_back(e.support_mm);
        swing_foot.push_back(e.swing_mm);
        headings.push_back(e.heading_deg);
      }
      support[s] = mean_sd(feet);
      const MeanSd a = mean_sd(support_foot), b = mean_sd(swing_foot);
      row[s == 0 ? "left_support" : "right_support"] = {{"trials", feet.size()},
                                                        {"foot_mm_mean", support[s].mean},
                                                        {"foot_mm_sd", support[s].sd},
                                                        {"support_foot_mm_mean", a.mean},
                                                        {"swing_foot_mm_mean", b.mean}};
    }
    heading = mean_sd(headings);
    row["heading_deg_mean"] = heading.mean;
    row["heading_deg_sd"] = heading.sd;
    table.push_back(row);
    char l[32], r[32], h[32];
    std::snprintf(l, sizeof l, "%.2f +- %.2f", support[0].mean, support[0].sd);
    std::snprintf(r, sizeof r, "%.2f +- %.2f", support[1].mean, support[1].sd);
    std::snprintf(h, sizeof h, "%.3f +- %.3f", heading.mean, heading.sd);
    std::printf("%-42s %-17s %-17s %-14s\n", variants[v].name, l, r, h);
  }
  std::printf(
      "paper 001 (real NAO, Kinect): left support 16.82 +- 11.64, right support 15.45 +- "
      "9.20\n");
  if (refused > 0) std::printf("%zu frames refused (see the warnings)\n", refused);
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << nlohmann::json{{"table", table}, {"trials", trials_json}, {"refused", refused}}.dump(2)
        << "\n";
    if (!out) {
      spdlog::error("{}: cannot write", o.json);
      return 1;
    }
  }
  return refused == 0 ? 0 : 1;
}

}  // namespace stepmap::apps
