// Calibration against known answers: OpenCV's published calibration of its 9x6 sample images,
// boards rendered with known intrinsics, a fixed overhead camera's floor pose, and the
// marker-body-to-camera transform from mocap poses paired with board views.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>

#include "stepmap/calib/camera_calibration.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/localize/rigid_body.h"
#include "stepmap/sim/calibration_target.h"
#include "stepmap/tests/prng.h"
#include "stepmap/tests/test_data.h"

namespace stepmap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Pose rot(double angle, const Eigen::Vector3d& axis,
         const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

double angle_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("stepmap_test_" + name + "_" +
              std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Calibration, OpenCvSampleImagesReproduceThePublishedResult) {
  STEPMAP_REQUIRE_TEST_FILE(folder, "calibration/opencv-chessboard-9x6");
  auto board = calib::parse_board("9x6", 0.025);
  ASSERT_TRUE(board.ok());
  calib::IntrinsicsOptions options;
  options.fix_aspect = true;  // the published run used flags 2 (CALIB_FIX_ASPECT_RATIO)
  auto run = calib::calibrate_intrinsics_from_folder(folder, *board, options);
  ASSERT_TRUE(run.ok()) << run.message();
  EXPECT_EQ(run->used_views.size(), 13u);
  const CameraModel& c = run->calibration.camera;
  std::printf(
      "OpenCV sample: fx %.4f fy %.4f cx %.4f cy %.4f rms %.4f (published 535.9157, "
      "535.9157, 342.2832, 235.5708, 0.3926)\n",
      c.fx, c.fy, c.cx, c.cy, run->calibration.rms_px);
  // Published (samples/data/left_intrinsics.yml): within 1 px and 0.05 px RMS.
  EXPECT_NEAR(c.fx, 535.9157, 1.0);
  EXPECT_NEAR(c.fy, 535.9157, 1.0);
  EXPECT_NEAR(c.cx, 342.2832, 1.0);
  EXPECT_NEAR(c.cy, 235.5708, 1.0);
  EXPECT_NEAR(run->calibration.rms_px, 0.3926, 0.05);
  // left02 is the published outlier view (1.18 px).
  const auto it = std::find(run->used_views.begin(), run->used_views.end(), "left02.jpg");
  ASSERT_NE(it, run->used_views.end());
  const double left02 =
      run->calibration.per_view_rms_px[static_cast<std::size_t>(it - run->used_views.begin())];
  EXPECT_GT(left02, 0.8);
}

CameraModel test_camera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 520;
  c.fy = 516;
  c.cx = 324.5;
  c.cy = 238.0;
  c.distortion.k1 = -0.27;
  c.distortion.k2 = 0.08;
  c.distortion.p1 = 0.0008;
  c.distortion.p2 = -0.0004;
  return c;
}

// A board in front of the camera at distance d, tilted about x and y, shifted in the image.
Pose view_of_board(const calib::BoardSpec& b, double d, double tilt_x, double tilt_y, double dx,
                   double dy) {
  const Eigen::Vector3d centre(0.5 * (b.cols - 1) * b.square_m, 0.5 * (b.rows - 1) * b.square_m, 0);
  Pose T = rot(tilt_x, Eigen::Vector3d::UnitX()) * rot(tilt_y, Eigen::Vector3d::UnitY());
  T.translation() = Eigen::Vector3d(dx, dy, d);
  Pose centre_shift = Pose::Identity();
  centre_shift.translation() = -centre;
  return T * centre_shift;  // T_cam_board
}

TEST(Calibration, RenderedBoardsRecoverKnownIntrinsics) {
  const CameraModel truth = test_camera();
  const calib::BoardSpec board{9, 6, 0.04};
  std::vector<calib::BoardView> views;
  const double tilts[][4] = {
      {0.0, 0.0, 0.0, 0.0},     {0.5, 0.0, 0.05, 0.02},    {-0.5, 0.1, -0.05, 0},
      {0.1, 0.5, 0.0, 0.05},    {0.0, -0.5, 0.02, -0.05},  {0.35, 0.35, -0.1, -0.06},
      {-0.35, -0.3, 0.1, 0.06}, {0.3, -0.35, 0.12, -0.08}, {-0.3, 0.3, -0.12, 0.08},
      {0.2, 0.0, 0.15, 0.1},    {0.0, 0.2, -0.15, -0.1},   {0.15, -0.15, 0.0, 0.12}};
  int k = 0;
  for (const auto& t : tilts) {
    sim::TargetRenderOptions render;
    render.supersample = 3;
    render.noise_sigma = 2.0;
    render.seed = 100 + static_cast<std::uint64_t>(k);
    const Pose T_cam_board = view_of_board(board, 0.55 + 0.05 * (k % 3), t[0], t[1], t[2], t[3]);
    const ImageRGB8 image = sim::render_checkerboard({board.cols, board.rows, board.square_m, 1},
                                                     truth, T_cam_board, render);
    auto corners = calib::detect_corners(image, board);
    ASSERT_TRUE(corners.ok()) << "view " << k << ": " << corners.message();
    views.push_back({"view" + std::to_string(k++), std::move(*corners)});
  }
  auto run = calib::calibrate_intrinsics(views, truth.width, truth.height, board);
  ASSERT_TRUE(run.ok()) << run.message();
  const CameraModel& c = run->calibration.camera;
  std::printf(
      "rendered boards: fx %.3f (%.3f) fy %.3f (%.3f) cx %.3f (%.3f) cy %.3f (%.3f) rms "
      "%.3f px\n",
      c.fx, truth.fx, c.fy, truth.fy, c.cx, truth.cx, c.cy, truth.cy, run->calibration.rms_px);
  // Within 0.5 % (the bound); principal point relative to the focal length.
  EXPECT_NEAR(c.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(c.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(c.cx, truth.cx, 0.005 * truth.fx);
  EXPECT_NEAR(c.cy, truth.cy, 0.005 * truth.fy);
  EXPECT_LT(run->calibration.rms_px, 0.3);
  // The whole model: distorted projections agree over the image (to 0.5 px).
  double worst = 0;
  for (double x = -0.5; x <= 0.5; x += 0.05) {
    for (double y = -0.38; y <= 0.38; y += 0.05) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(calib::project(truth, {x, y, 1}, a));
      ASSERT_TRUE(calib::project(c, {x, y, 1}, b));
      if (a.x() < 0 || a.y() < 0 || a.x() > 640 || a.y() > 480) continue;
      worst = std::max(worst, (a - b).norm());
    }
  }
  EXPECT_LT(worst, 0.5);
}

TEST(Calibration, TooFewViewsAndEmptyFoldersAreErrors) {
  const calib::BoardSpec board{9, 6, 0.025};
  auto run = calib::calibrate_intrinsics({{"a", {}}}, 640, 480, board);
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.message().find("found in 0 views"), std::string::npos) << run.message();
  const auto dir = temp_dir("noboards");
  cv::Mat blank(120, 160, CV_8UC1, cv::Scalar(128));
  std::ofstream(dir / "notes.txt") << "not an image";
  std::ofstream(dir / "broken.png") << "not a png";
  auto folder = calib::calibrate_intrinsics_from_folder(dir.string(), board);
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.message().find("broken.png"), std::string::npos) << folder.message();
  EXPECT_FALSE(calib::parse_board("9by6", 0.025).ok());
  EXPECT_FALSE(calib::parse_board("9x1", 0.025).ok());
  EXPECT_FALSE(calib::parse_board("9x6", -1).ok());
  std::filesystem::remove_all(dir);
}

TEST(Calibration, FileRoundTripAndMissingFields) {
  CameraCalibration c;
  c.camera = test_camera();
  c.rms_px = 0.25;
  c.per_view_rms_px = {0.2, 0.3};
  c.board_width = 9;
  c.board_height = 6;
  c.square_size_m = 0.025;
  c.T_world_cam = rot(0.3, {1, 2, 3}, {0.1, 0.2, 2.74});
  const auto dir = temp_dir("calibfile");
  const std::string path = (dir / "calib.yaml").string();
  ASSERT_TRUE(write_calibration(path, c).ok());
  auto back = read_calibration(path);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->camera.width, 640u);
  EXPECT_DOUBLE_EQ(back->camera.fx, c.camera.fx);
  EXPECT_DOUBLE_EQ(back->camera.distortion.k1, c.camera.distortion.k1);
  EXPECT_DOUBLE_EQ(back->camera.distortion.p2, c.camera.distortion.p2);
  EXPECT_EQ(back->per_view_rms_px.size(), 2u);
  ASSERT_TRUE(back->T_world_cam.has_value());
  EXPECT_LT((back->T_world_cam->matrix() - c.T_world_cam->matrix()).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(write_ros_camera_info((dir / "ros.yaml").string(), c, "head").ok());
  std::ifstream ros(dir / "ros.yaml");
  const std::string text((std::istreambuf_iterator<char>(ros)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("distortion_model: plumb_bob"), std::string::npos);
  EXPECT_NE(text.find("projection_matrix"), std::string::npos);

  std::ofstream(dir / "bad.yaml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  auto bad = read_calibration((dir / "bad.yaml").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("camera_matrix"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("bad.yaml"), std::string::npos) << bad.message();
  EXPECT_FALSE(read_calibration((dir / "missing.yaml").string()).ok());
  std::filesystem::remove_all(dir);
}

// Paper 001's overhead camera: 2.74 m above the floor, looking down, Kinect-like intrinsics; the
// asymmetric 13x12 board lies on the floor. Both board headings must give the right pose (an
// asymmetric board has one pose on the floor, not two).
TEST(Calibration, OverheadCameraFloorPose) {
  CameraModel kinect;
  kinect.width = 640;
  kinect.height = 480;
  kinect.fx = kinect.fy = 525;
  kinect.cx = 319.5;
  kinect.cy = 239.5;
  kinect.distortion.k1 = 0.05;
  kinect.distortion.k2 = -0.1;
  // Camera at 2.74 m, optical axis down, tilted 3 degrees, image x along world x.
  Pose T_world_cam = rot(std::numbers::pi, Eigen::Vector3d::UnitX(), {0.12, -0.05, 2.74}) *
                     rot(3 * kDeg, Eigen::Vector3d::UnitY());
  const sim::Checkerboard target = sim::paper001_board();
  const calib::BoardSpec board{target.inner_cols, target.inner_rows, target.square_m};
  for (double yaw : {0.2, 0.2 + std::numbers::pi}) {
    // Face up on the floor: board z points down into the floor.
    const Eigen::Vector3d centre(0.5 * (board.cols - 1) * board.square_m,
                                 0.5 * (board.rows - 1) * board.square_m, 0);
    Pose T_world_board = rot(yaw, Eigen::Vector3d::UnitZ(), {0.1, 0.05, 0}) *
                         rot(std::numbers::pi, Eigen::Vector3d::UnitX());
    T_world_board.translation() -= T_world_board.linear() * centre;
    // Four frames of the fixed camera (independent pixel noise) of the one placement.
    std::vector<calib::FloorBoardView> frames;
    for (std::uint64_t frame = 0; frame < 4; ++frame) {
      sim::TargetRenderOptions render;
      render.noise_sigma = 2.0;
      render.seed = 300 + frame;
      const ImageRGB8 image =
          sim::render_checkerboard(target, kinect, T_world_cam.inverse() * T_world_board, render);
      auto corners = calib::detect_corners(image, board);
      ASSERT_TRUE(corners.ok()) << corners.message();
      frames.push_back({std::move(*corners), T_world_board});
    }
    auto pose = calib::floor_pose(kinect, board, frames);
    ASSERT_TRUE(pose.ok()) << pose.message();
    const double dt = (pose->T_world_cam.translation() - T_world_cam.translation()).norm();
    const double dr = angle_deg(pose->T_world_cam, T_world_cam);
    std::printf("floor pose (board yaw %.2f): %.2f mm, %.4f deg, rms %.3f px\n", yaw, dt * 1000, dr,
                pose->rms_px);
    EXPECT_LT(dt, 0.005);
    EXPECT_LT(dr, 0.2);
  }
}

// Hand-eye: a head camera on a marker body views a board fixed in the world from 16 poses; body
// poses come from Kabsch fits of markers with 0.5 mm noise, corners from rendered images.
TEST(Calibration, HandEyeRecoversTheMarkerToCameraTransform) {
  test::Prng rng(41);
  const CameraModel camera = test_camera();
  const calib::BoardSpec board{9, 6, 0.04};
  const sim::Checkerboard target{9, 6, 0.04, 1};
  const Pose T_body_cam = rot(0.3, {0.2, 1, 0.1}, {0.06, -0.03, 0.09});
  const Pose T_world_board = rot(-std::numbers::pi / 2, Eigen::Vector3d::UnitX(), {1.5, 0.4, 1.2});
  const std::vector<Eigen::Vector3d> tree{
      {0.27, 0.04, 0.02}, {-0.14, 0.25, 0.05}, {-0.17, -0.21, 0.09}, {0.04, -0.08, 0.27}};
  std::vector<calib::HandEyeView> views;
  // With body poses held exact, 16 views gave 0.16 deg and 32 gave 0.07 (rotation about the
  // optical axis is weakly observed when every view looks at the board's centre); the joint fit
  // with the markers reaches 0.03 deg on these 24.
  const int nviews = 24;
  for (int k = 0; k < nviews; ++k) {
    // Camera 0.6-0.8 m in front of the board, looking at its centre from varied directions.
    const Pose T_cam_board =
        view_of_board(board, 0.6 + 0.1 * (k % 3), 0.6 * std::sin(1.7 * k), 0.6 * std::cos(1.3 * k),
                      0.08 * std::sin(k), 0.05 * std::cos(2.1 * k));
    const Pose spin = rot(0.8 * std::sin(0.9 * k), Eigen::Vector3d::UnitZ());
    const Pose T_cam_board_spun = spin * T_cam_board;
    const Pose T_world_body = T_world_board * T_cam_board_spun.inverse() * T_body_cam.inverse();
    std::vector<Eigen::Vector3d> seen;
    for (const auto& m : tree) {
      seen.push_back(T_world_body * m +
                     0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    }
    auto fit = localize::fit_rigid_body(tree, seen);
    ASSERT_TRUE(fit.ok()) << fit.message();
    sim::TargetRenderOptions render;
    render.supersample = 3;
    render.noise_sigma = 2.0;
    render.seed = 200 + static_cast<std::uint64_t>(k);
    const ImageRGB8 image = sim::render_checkerboard(target, camera, T_cam_board_spun, render);
    auto corners = calib::detect_corners(image, board);
    ASSERT_TRUE(corners.ok()) << "view " << k << ": " << corners.message();
    views.push_back({fit->T_world_body, std::move(*corners), seen});
  }
  calib::HandEyeOptions options;
  options.markers_in_body = tree;
  auto pose_only = calib::calibrate_hand_eye(camera, board, views);  // body poses as exact
  ASSERT_TRUE(pose_only.ok()) << pose_only.message();
  std::printf("hand-eye, body poses held exact: %.3f mm, %.4f deg\n",
              (pose_only->T_body_cam.translation() - T_body_cam.translation()).norm() * 1000,
              angle_deg(pose_only->T_body_cam, T_body_cam));
  auto result = calib::calibrate_hand_eye(camera, board, views, options);
  ASSERT_TRUE(result.ok()) << result.message();
  const double dt = (result->T_body_cam.translation() - T_body_cam.translation()).norm();
  const double dr = angle_deg(result->T_body_cam, T_body_cam);
  std::printf(
      "hand-eye over %zu views, joint fit: %.3f mm, %.4f deg; reprojection %.3f px -> %.3f "
      "px, markers %.3f mm\n",
      result->views, dt * 1000, dr, result->initial_rms_px, result->rms_px,
      result->marker_rms_m * 1000);
  EXPECT_TRUE(result->joint_fit);
  EXPECT_LT(dt, 0.002);
  EXPECT_LT(dr, 0.2);

  // Rotations about one axis only do not determine the transform: refused with the
  // reason.
  std::vector<calib::HandEyeView> flat;
  for (int k = 0; k < 5; ++k) {
    flat.push_back(
        {rot(0.2 * k, Eigen::Vector3d::UnitZ()) * views[0].T_world_body, views[0].corners, {}});
  }
  auto degenerate = calib::calibrate_hand_eye(camera, board, flat);
  ASSERT_FALSE(degenerate.ok());
  EXPECT_NE(degenerate.message().find("one axis"), std::string::npos) << degenerate.message();
  EXPECT_FALSE(calib::calibrate_hand_eye(camera, board, {views[0], views[1]}).ok());
}

}  // namespace
}  // namespace stepmap

#include "stepmap/calib/tof_offsets.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap {
namespace {

// The ToF offset mask from 100 frames of the simulator's wall at 1.5 m, against the offsets the
// simulator injected: it must remove at least 90 % of the offset error (the bound).
TEST(Calibration, TofOffsetMaskFromAWallRemovesTheInjectedOffsets) {
  const sim::Scene wall = sim::tof_wall_scene(1.5);
  auto traced = sim::TracedScene::build(wall, 0);
  ASSERT_TRUE(traced.ok());
  const CameraModel tof = sim::swissranger_sr2();
  const sim::CameraRays rays = sim::make_camera_rays(tof, 2);
  // The sensor 1 m above the floor looking along +x at the wall: in the camera frame the wall is
  // the plane z = 1.5.
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.0);
  std::vector<DepthImage> frames;
  std::vector<float> injected;
  for (std::uint64_t k = 0; k < 100; ++k) {
    sim::TofOptions options;
    options.frame = k;
    sim::TofFrame f = sim::render_tof(*traced, rays, T, options);
    if (injected.empty()) injected = f.offsets;
    frames.push_back(std::move(f.range));
  }
  auto mask = calib::estimate_tof_offsets(frames, tof, Eigen::Vector3d::UnitZ(), 1.5);
  ASSERT_TRUE(mask.ok()) << mask.message();
  double before = 0, after = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < injected.size(); ++i) {
    if (!std::isfinite((*mask)[i])) continue;
    before += injected[i] * injected[i];
    after += ((*mask)[i] - injected[i]) * ((*mask)[i] - injected[i]);
    ++n;
  }
  const double removed = 1.0 - std::sqrt(after / before);
  std::printf(
      "ToF offset mask: %zu of %zu pixels, offset RMS %.2f mm -> %.2f mm left (%.1f %% removed)\n",
      n, injected.size(), 1000 * std::sqrt(before / n), 1000 * std::sqrt(after / n), 100 * removed);
  EXPECT_GE(n, injected.size() * 95 / 100);
  EXPECT_GE(removed, 0.90);
  // Refused: too few frames, frames of the wrong size.
  EXPECT_FALSE(calib::estimate_tof_offsets({frames[0]}, tof, Eigen::Vector3d::UnitZ(), 1.5).ok());
  std::vector<DepthImage> wrong(12, DepthImage(10, 10));
  EXPECT_FALSE(calib::estimate_tof_offsets(wrong, tof, Eigen::Vector3d::UnitZ(), 1.5).ok());
}

}  // namespace
}  // namespace stepmap

namespace stepmap {
namespace {

// The ToF's own intrinsics by Zhang's method on its amplitude images (paper 000, section IV): an
// SR-2 (160 x 124, non-square pixels) given a lens distortion, 16 views of a 5 x 4 board of
// 90 mm squares at 0.9 .. 1.2 m (18 px squares: at 60 mm, 12 x 9 px, the corner detector's own
// bias moved fx by 0.7 %), rendered as the sensor's 16-bit amplitude (reflectivity, range
// fall-off, incidence, 2 % noise), written as the PNGs it records, and calibrated from the folder.
TEST(Calibration, TofIntrinsicsFromAmplitudeImages) {
  CameraModel truth = sim::swissranger_sr2();
  truth.distortion.k1 = -0.18;
  truth.distortion.k2 = 0.06;
  const calib::BoardSpec board{5, 4, 0.09};
  const auto dir = temp_dir("tof_amplitude");
  // Tilted views, then views pushed toward the image's corners and edges (the distortion is
  // learnt where the corners reach).
  const double tilts[][4] = {
      {0.0, 0.0, 0.0, 0.0},     {0.45, 0.0, 0.05, 0.02},   {-0.45, 0.1, -0.05, 0},
      {0.1, 0.45, 0.0, 0.04},   {0.0, -0.45, 0.02, -0.04}, {0.3, 0.3, -0.08, -0.05},
      {-0.3, -0.3, 0.08, 0.05}, {0.3, -0.3, 0.1, -0.06},   {-0.3, 0.3, -0.1, 0.06},
      {0.1, 0.0, 0.2, 0.14},    {0.0, 0.1, -0.2, -0.14},   {-0.1, 0.1, 0.2, -0.14},
      {0.1, -0.1, -0.2, 0.14},  {0.0, 0.2, 0.22, 0.0},     {0.2, 0.0, -0.22, 0.0},
      {0.1, 0.1, 0.0, 0.16}};
  int k = 0;
  // The image region the boards' corners covered (the model is learnt there only).
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (const auto& t : tilts) {
    sim::AmplitudeRenderOptions render;
    render.seed = 300 + static_cast<std::uint64_t>(k);
    const Pose T_cam_board = view_of_board(board, 0.9 + 0.1 * (k % 4), t[0], t[1], t[2], t[3]);
    for (const Eigen::Vector3d& corner : calib::board_points(board)) {
      Eigen::Vector2d px;
      if (!calib::project(truth, T_cam_board * corner, px)) continue;
      if (px.x() < 0 || px.y() < 0 || px.x() > truth.width || px.y() > truth.height) continue;
      u0 = std::min(u0, px.x());
      u1 = std::max(u1, px.x());
      v0 = std::min(v0, px.y());
      v1 = std::max(v1, px.y());
    }
    DepthImage amplitude(truth.width, truth.height);
    amplitude.metres = sim::render_checkerboard_amplitude(
        {board.cols, board.rows, board.square_m, 1}, truth, T_cam_board, render);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k++);
    ASSERT_TRUE(write_depth_png16((dir / name).string(), amplitude, 1.0).ok());
  }
  calib::IntrinsicsOptions options;
  options.zero_tangent = true;
  auto run = calib::calibrate_intrinsics_from_folder(dir.string(), board, options);
  ASSERT_TRUE(run.ok()) << run.message();
  for (const auto& s : run->skipped_views) std::printf("skipped %s\n", s.c_str());
  const CameraModel& c = run->calibration.camera;
  std::printf(
      "ToF amplitude boards (%zu of 16 used): fx %.3f (%.3f) fy %.3f (%.3f) cx %.3f (%.3f) cy "
      "%.3f (%.3f) k1 %.4f (%.4f) rms %.3f px\n",
      run->used_views.size(), c.fx, truth.fx, c.fy, truth.fy, c.cx, truth.cx, c.cy, truth.cy,
      c.distortion.k1, truth.distortion.k1, run->calibration.rms_px);
  EXPECT_GE(run->used_views.size(), 13u);
  // Focal lengths within 0.5 %, the principal point within 1 px (Zhang's weakest parameter, at
  // 160 px and 0.1 px of corner error), k1 within 0.01.
  EXPECT_NEAR(c.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(c.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(c.cx, truth.cx, 1.0);
  EXPECT_NEAR(c.cy, truth.cy, 1.0);
  EXPECT_NEAR(c.distortion.k1, truth.distortion.k1, 0.01);
  // The whole model where the boards were: distorted projections of the same rays agree.
  double worst = 0;
  for (double x = -0.45; x <= 0.45; x += 0.01) {
    for (double y = -0.45; y <= 0.45; y += 0.01) {
      Eigen::Vector2d a, b;
      if (!calib::project(truth, {x, y, 1}, a) || !calib::project(c, {x, y, 1}, b)) continue;
      if (a.x() < u0 || a.y() < v0 || a.x() > u1 || a.y() > v1) continue;
      worst = std::max(worst, (a - b).norm());
    }
  }
  std::printf("corners covered u %.1f..%.1f, v %.1f..%.1f px; worst difference there %.3f px\n", u0,
              u1, v0, v1, worst);
  // Within 1 px: the extremes of the covered region are where k2 and k3 trade off (0.86 px seen).
  EXPECT_LT(worst, 1.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
