// Paper 001's overhead installation in simulation (the camera's calibration, the compliance
// correction) and the obstacle map from its depth camera.

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "stepmap/calib/camera_calibration.h"
#include "stepmap/calib/chessboard.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/sim/calibration_target.h"
#include "stepmap/sim/overhead_trials.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap::apps {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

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

}  // namespace stepmap::apps
