// The sensor set-up commands end to end: a recording of a mocap-tracked head camera looking at a
// fixed board (rendered images, 240 Hz marker noise, a latency between the clocks) goes through
// `stepmap calibrate extrinsics`, and the T_body_sensor it writes is compared with the truth;
// `stepmap mocap info/convert` on real files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/recording.h"
#include "stepmap/sim/calibration_target.h"
#include "stepmap/tests/cli.h"
#include "stepmap/tests/prng.h"
#include "stepmap/tests/test_data.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::run_stepmap;

Pose rot(double angle, const Eigen::Vector3d& axis,
         const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

// The camera looks at the board from a smoothly varying direction: tilts and spin at
// incommensurate frequencies, so 24 frames over 6 s see it from well-spread poses.
Pose T_cam_board_at(double t) {
  const double tx = 0.6 * std::sin(1.9 * t), ty = 0.6 * std::cos(1.3 * t + 0.3),
               spin = 0.8 * std::sin(0.7 * t);
  const Eigen::Vector3d centre(4 * 0.04, 2.5 * 0.04, 0);
  Pose view = rot(spin, Eigen::Vector3d::UnitZ()) * rot(tx, Eigen::Vector3d::UnitX()) *
              rot(ty, Eigen::Vector3d::UnitY());
  view.translation() = Eigen::Vector3d(0.08 * std::sin(t), 0.05 * std::cos(2.1 * t),
                                       0.65 + 0.08 * std::sin(0.5 * t));
  Pose shift = Pose::Identity();
  shift.translation() = -centre;
  return view * shift;
}

TEST(SensorSetupCli, ExtrinsicsFromARecordedBoardSession) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_extrinsics_session";
  fs::remove_all(dir);
  fs::create_directories(dir / "head_camera");
  test::Prng rng(51);
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 520;
  camera.fy = 516;
  camera.cx = 324.5;
  camera.cy = 238;
  camera.distortion.k1 = -0.27;
  camera.distortion.k2 = 0.08;
  CameraCalibration calibration;
  calibration.camera = camera;
  ASSERT_TRUE(write_calibration((dir / "head_camera.yaml").string(), calibration).ok());

  const Pose T_body_cam = rot(0.3, {0.2, 1, 0.1}, {0.06, -0.03, 0.09});
  const Pose T_world_board = rot(-std::numbers::pi / 2, Eigen::Vector3d::UnitX(), {1.5, 0.4, 1.2});
  MocapBody body{
      "head",
      {"h1", "h2", "h3", "h4"},
      {{0.27, 0.04, 0.02}, {-0.14, 0.25, 0.05}, {-0.17, -0.21, 0.09}, {0.04, -0.08, 0.27}},
      "",
      std::nullopt};
  ASSERT_TRUE(write_bodies((dir / "bodies.yaml").string(), {body}).ok());
  ASSERT_TRUE(write_sensors((dir / "sensors.yaml").string(),
                            {{"head_camera", "camera", "head_camera.yaml", "head"}})
                  .ok());

  // Mocap at 240 Hz, stamped 6 ms late (so sensor time + 0.006 = mocap time).
  const double latency = 0.006, duration = 6.2;
  MocapTrial trial;
  trial.rate_hz = 240;
  trial.labels = body.marker_labels;
  for (int f = 0; f * (1.0 / 240) < duration; ++f) {
    const double t = f / 240.0;
    trial.times.push_back(t + latency);
    const Pose T_world_body = T_world_board * T_cam_board_at(t).inverse() * T_body_cam.inverse();
    for (const auto& m : body.markers_in_body) {
      trial.positions.push_back(T_world_body * m +
                                0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    }
  }
  trial.first_frame = 1;
  ASSERT_TRUE(write_trc((dir / "mocap.trc").string(), trial).ok());
  std::vector<FrameEntry> frames;
  for (int k = 0; k < 24; ++k) {
    const double t = 0.1 + 0.25 * k + 0.0013;  // off the mocap grid
    sim::TargetRenderOptions render;
    render.supersample = 2;
    render.noise_sigma = 2.0;
    render.seed = 500 + static_cast<std::uint64_t>(k);
    const ImageRGB8 image =
        sim::render_checkerboard({9, 6, 0.04, 1}, camera, T_cam_board_at(t), render);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    ASSERT_TRUE(write_png((dir / "head_camera" / name).string(), image).ok());
    frames.push_back({static_cast<std::uint32_t>(k), t, {name}});
  }
  ASSERT_TRUE(write_frames_csv((dir / "head_camera" / "frames.csv").string(), frames).ok());

  const auto [status, output] =
      run_stepmap("calibrate extrinsics --recording " + dir.string() +
                  " --sensor head_camera --board 9x6 --square 0.04 --offset 0.006");
  ASSERT_EQ(status, 0) << output;
  auto bodies = read_bodies((dir / "bodies.yaml").string());
  ASSERT_TRUE(bodies.ok()) << bodies.message();
  ASSERT_TRUE(bodies->at(0).T_body_sensor.has_value()) << output;
  const Pose& estimate = *bodies->at(0).T_body_sensor;
  const double dt = (estimate.translation() - T_body_cam.translation()).norm();
  const double dr = Eigen::AngleAxisd(estimate.linear().transpose() * T_body_cam.linear()).angle() *
                    180 / std::numbers::pi;
  std::printf("%s extrinsics from the recording: %.3f mm, %.4f deg\n", output.c_str(), dt * 1000,
              dr);
  EXPECT_LT(dt, 0.002);
  EXPECT_LT(dr, 0.2);
  EXPECT_EQ(bodies->at(0).sensor, "head_camera");

  // Without the clock offset the moving camera's poses are 6 ms stale (the head turns about
  // 0.4 degrees in that time): the transform comes out visibly wrong, which is what the camera
  // path's offset estimate has to prevent.
  const auto [status_no_offset, output_no_offset] = run_stepmap(
      "calibrate extrinsics --recording " + dir.string() +
      " --sensor head_camera --board 9x6 --square 0.04 --out " + (dir / "b2.yaml").string());
  ASSERT_EQ(status_no_offset, 0) << output_no_offset;
  auto stale = read_bodies((dir / "b2.yaml").string());
  ASSERT_TRUE(stale.ok()) << stale.message();
  const Pose& stale_estimate = *stale->at(0).T_body_sensor;
  const double stale_dr =
      Eigen::AngleAxisd(stale_estimate.linear().transpose() * T_body_cam.linear()).angle() * 180 /
      std::numbers::pi;
  std::printf("without the clock offset: %.4f deg\n", stale_dr);
  EXPECT_GT(stale_dr, 5 * dr);
  fs::remove_all(dir);
}

// `stepmap calibrate floor` on rendered frames of paper 001's overhead camera: a 13x12 board of
// 50 mm squares with its first inner corner at (0.3, -0.2) on the floor, heading 30 degrees.
TEST(SensorSetupCli, FloorPoseOfTheOverheadCamera) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_floor_session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  CameraCalibration calibration;
  calibration.camera.width = 640;
  calibration.camera.height = 480;
  calibration.camera.fx = calibration.camera.fy = 525;
  calibration.camera.cx = 319.5;
  calibration.camera.cy = 239.5;
  ASSERT_TRUE(write_calibration((dir / "kinect.yaml").string(), calibration).ok());
  const Pose T_world_cam = rot(std::numbers::pi, Eigen::Vector3d::UnitX(), {0.55, 0.1, 2.74}) *
                           rot(0.04, Eigen::Vector3d::UnitY());
  const double yaw = 30 * std::numbers::pi / 180;
  const Pose T_world_board = rot(yaw, Eigen::Vector3d::UnitZ(), {0.3, -0.2, 0}) *
                             rot(std::numbers::pi, Eigen::Vector3d::UnitX());
  std::string images;
  for (int k = 0; k < 3; ++k) {
    sim::TargetRenderOptions render;
    render.noise_sigma = 2;
    render.seed = 700 + static_cast<std::uint64_t>(k);
    const ImageRGB8 image = sim::render_checkerboard(sim::paper001_board(), calibration.camera,
                                                     T_world_cam.inverse() * T_world_board, render);
    const fs::path file = dir / ("floor" + std::to_string(k) + ".png");
    ASSERT_TRUE(write_png(file.string(), image).ok());
    images += " --image " + file.string();
  }
  const auto [status, output] =
      run_stepmap("calibrate floor" + images + " --calib " + (dir / "kinect.yaml").string() +
                  " --board 13x12 --square 0.05 --board-pose 0.3,-0.2,30 --out " +
                  (dir / "floor.yaml").string());
  ASSERT_EQ(status, 0) << output;
  auto floor = read_calibration((dir / "floor.yaml").string());
  ASSERT_TRUE(floor.ok()) << floor.message();
  ASSERT_TRUE(floor->T_world_cam.has_value());
  const double dt = (floor->T_world_cam->translation() - T_world_cam.translation()).norm();
  const double dr =
      Eigen::AngleAxisd(floor->T_world_cam->linear().transpose() * T_world_cam.linear()).angle() *
      180 / std::numbers::pi;
  std::printf("%sfloor pose: %.2f mm, %.4f deg\n", output.c_str(), dt * 1000, dr);
  EXPECT_LT(dt, 0.005);
  EXPECT_LT(dr, 0.2);
  const auto [bad_status, bad_output] =
      run_stepmap("calibrate floor --image " + (dir / "floor0.png").string() + " --calib " +
                  (dir / "missing.yaml").string() + " --out " + (dir / "x.yaml").string());
  EXPECT_EQ(bad_status, 2);  // an unreadable input file
  EXPECT_NE(bad_output.find("missing.yaml"), std::string::npos) << bad_output;
  fs::remove_all(dir);
}

TEST(SensorSetupCli, MocapInfoAndConvert) {
  STEPMAP_REQUIRE_TEST_FILE(c3d, "mocap/motion-analysis/Res16bits.c3d");
  auto [status, output] = run_stepmap("mocap info " + c3d.string());
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("rate 100 Hz, 100 frames from frame 1"), std::string::npos) << output;
  EXPECT_NE(output.find("44 markers"), std::string::npos) << output;
  const fs::path out = fs::temp_directory_path() / "stepmap_convert_test.trc";
  std::tie(status, output) = run_stepmap("mocap convert " + c3d.string() + " " + out.string());
  ASSERT_EQ(status, 0) << output;
  auto back = read_trc(out.string());
  ASSERT_TRUE(back.ok()) << back.message();
  auto original = read_c3d(c3d.string());
  ASSERT_TRUE(original.ok());
  ASSERT_EQ(back->trial.frame_count(), original->trial.frame_count());
  for (std::size_t i = 0; i < back->trial.positions.size(); ++i) {
    const auto& a = back->trial.positions[i];
    const auto& b = original->trial.positions[i];
    ASSERT_EQ(marker_seen(a), marker_seen(b));
    if (marker_seen(a)) {
      ASSERT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  fs::remove(out);
  std::tie(status, output) = run_stepmap("mocap info /nonexistent.c3d");
  EXPECT_EQ(status, 2);  // an unreadable input file
  EXPECT_NE(output.find("cannot open"), std::string::npos) << output;
}

}  // namespace
}  // namespace stepmap

#include "stepmap/core/depth_image.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap {
namespace {

TEST(SensorSetupCli, TofOffsetMaskFromWallFrames) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_tof_wall";
  fs::remove_all(dir);
  fs::create_directories(dir / "wall");
  CameraCalibration calibration;
  calibration.camera = sim::swissranger_sr2();
  ASSERT_TRUE(write_calibration((dir / "tof.yaml").string(), calibration).ok());
  auto traced = sim::TracedScene::build(sim::tof_wall_scene(2.0), 0);
  ASSERT_TRUE(traced.ok());
  const sim::CameraRays rays = sim::make_camera_rays(calibration.camera, 2);
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.0);
  std::vector<FrameEntry> frames;
  std::vector<float> injected;
  // What is left after averaging is the range noise over N frames, 4 mm/m x 2 m / sqrt(N): with
  // N = 200 that is 0.57 mm against offsets of 7.7 mm RMS.
  for (std::uint32_t k = 0; k < 200; ++k) {
    sim::TofOptions options;
    options.frame = k;
    const sim::TofFrame f = sim::render_tof(*traced, rays, T, options);
    injected = f.offsets;
    const std::string name = std::to_string(k) + ".tiff";
    ASSERT_TRUE(write_depth_tiff((dir / "wall" / name).string(), f.range).ok());
    frames.push_back({k, k / 15.0, {name}});
  }
  ASSERT_TRUE(write_frames_csv((dir / "wall" / "frames.csv").string(), frames).ok());
  const auto [status, output] =
      run_stepmap("calibrate tof --frames " + (dir / "wall").string() + " --calib " +
                  (dir / "tof.yaml").string() + " --wall-distance 2.0 --out " +
                  (dir / "tof_calibrated.yaml").string());
  ASSERT_EQ(status, 0) << output;
  auto back = read_calibration((dir / "tof_calibrated.yaml").string());
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->offset_mask, "tof_calibrated_offsets.tiff");
  EXPECT_DOUBLE_EQ(back->offset_valid_near, 1.5);
  EXPECT_DOUBLE_EQ(back->offset_valid_far, 2.5);
  auto mask = read_depth_tiff((dir / back->offset_mask).string());
  ASSERT_TRUE(mask.ok()) << mask.message();
  double before = 0, after = 0;
  for (std::size_t i = 0; i < injected.size(); ++i) {
    if (!std::isfinite(mask->metres[i])) continue;
    before += injected[i] * injected[i];
    after += (mask->metres[i] - injected[i]) * (mask->metres[i] - injected[i]);
  }
  std::printf("%scalibrate tof: %.1f %% of the injected offset error removed\n", output.c_str(),
              100 * (1 - std::sqrt(after / before)));
  EXPECT_GE(1 - std::sqrt(after / before), 0.9);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
