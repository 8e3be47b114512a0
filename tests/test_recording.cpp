// Recording layout, TUM RGB-D files and depth images: round trips, and bad files refused with the
// file, line and field named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "stepmap/core/depth_image.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/recording.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

MocapBody head_body() {
  MocapBody b;
  b.name = "head";
  b.marker_labels = {"h1", "h2", "h3", "h4"};
  b.markers_in_body = {
      {0.27, 0.04, 0.02}, {-0.14, 0.25, 0.05}, {-0.17, -0.21, 0.09}, {0.04, -0.08, 0.27}};
  b.sensor = "head_camera";
  b.T_body_sensor =
      make_pose({0.05, -0.02, 0.09}, Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized());
  return b;
}

void write_small_recording(const TempDir& dir) {
  ASSERT_TRUE(
      write_sensors(dir / "sensors.yaml", {{"head_camera", "camera", "head_camera.yaml", "head"}})
          .ok());
  ASSERT_TRUE(write_bodies(dir / "bodies.yaml", {head_body()}).ok());
  MocapTrial trial;
  trial.rate_hz = 240;
  trial.labels = {"h1", "h2", "h3", "h4", "goal1"};
  for (int f = 0; f < 5; ++f) {
    trial.times.push_back(f / 240.0);
    for (int m = 0; m < 5; ++m) trial.positions.emplace_back(0.1 * m, 0.2, 1.0 + 0.001 * f);
  }
  ASSERT_TRUE(write_trc(dir / "mocap.trc", trial).ok());
  fs::create_directories(dir.path / "head_camera");
  ASSERT_TRUE(write_frames_csv(dir / "head_camera/frames.csv",
                               {{0, 0.001, {"000000.png"}}, {1, 0.034, {"000001.png"}}})
                  .ok());
  RobotLog log{{"l_knee", "r_knee"}, {{0.0, true, {0.3, 0.25}}, {0.5, false, {0.28, 0.31}}}};
  ASSERT_TRUE(write_robot_csv(dir / "robot.csv", log).ok());
}

TEST(Recording, OpensTheLayoutItWrites) {
  TempDir dir("recording");
  write_small_recording(dir);
  auto rec = open_recording(dir.path.string());
  ASSERT_TRUE(rec.ok()) << rec.message();
  ASSERT_EQ(rec->sensors.size(), 1u);
  EXPECT_EQ(rec->sensors[0].body, "head");
  ASSERT_NE(rec->body("head"), nullptr);
  const MocapBody& body = *rec->body("head");
  ASSERT_TRUE(body.T_body_sensor.has_value());
  EXPECT_LT(
      (body.T_body_sensor->matrix() - head_body().T_body_sensor->matrix()).cwiseAbs().maxCoeff(),
      1e-12);
  EXPECT_EQ(rec->mocap.trial.frame_count(), 5u);
  const auto& frames = rec->frames.at("head_camera");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].t, 0.034);
  EXPECT_EQ(rec->frame_file("head_camera", frames[1]), dir.path / "head_camera" / "000001.png");
  ASSERT_TRUE(rec->has_robot);
  EXPECT_FALSE(rec->robot.states[1].left_support);
  EXPECT_EQ(rec->robot.states[1].joints[1], 0.31);
}

TEST(Recording, BadFilesNameTheFileLineAndField) {
  TempDir dir("badrecording");
  write_small_recording(dir);
  // A sensor on a body nobody defined.
  write_text(dir / "sensors.yaml",
             "sensors:\n  - {name: head_camera, kind: camera, body: torso}\n");
  auto rec = open_recording(dir.path.string());
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.message().find("torso"), std::string::npos) << rec.message();
  // An unknown field.
  write_text(dir / "sensors.yaml", "sensors:\n  - {name: c, kind: camera, colour: red}\n");
  auto sensors = read_sensors(dir / "sensors.yaml");
  ASSERT_FALSE(sensors.ok());
  EXPECT_NE(sensors.message().find("colour"), std::string::npos) << sensors.message();
  EXPECT_NE(sensors.message().find("line 2"), std::string::npos) << sensors.message();
  write_text(dir / "sensors.yaml", "sensors:\n  - {name: c, kind: lidar}\n");
  EXPECT_FALSE(read_sensors(dir / "sensors.yaml").ok());
  // frames.csv with a broken time.
  write_text(dir / "frames.csv", "frame,t,file\n0,0.0,a.png\n1,zero,b.png\n");
  auto frames = read_frames_csv(dir / "frames.csv");
  ASSERT_FALSE(frames.ok());
  EXPECT_NE(frames.message().find("frames.csv:3"), std::string::npos) << frames.message();
  write_text(dir / "frames.csv", "frame,t,file\n0,0.5,a.png\n1,0.4,b.png\n");
  EXPECT_FALSE(read_frames_csv(dir / "frames.csv").ok());  // time goes back
  write_text(dir / "frames.csv", "frame,t,file\n0,0.5\n");
  EXPECT_FALSE(read_frames_csv(dir / "frames.csv").ok());  // a field short
  // robot.csv with an unknown support foot.
  write_text(dir / "robot.csv", "t,support,knee\n0.0,both,0.1\n");
  auto robot = read_robot_csv(dir / "robot.csv");
  ASSERT_FALSE(robot.ok());
  EXPECT_NE(robot.message().find("support"), std::string::npos) << robot.message();
  // bodies.yaml: a marker without a position, a body with two markers.
  write_text(dir / "bodies.yaml", "bodies:\n  - name: b\n    markers:\n      - {label: a}\n");
  auto bodies = read_bodies(dir / "bodies.yaml");
  ASSERT_FALSE(bodies.ok());
  EXPECT_NE(bodies.message().find("line 4"), std::string::npos) << bodies.message();
  write_text(dir / "bodies.yaml",
             "bodies:\n  - name: b\n    markers:\n      - {label: a, position: [0, 0, 0]}\n"
             "      - {label: c, position: [1, 0, 0]}\n");
  EXPECT_FALSE(read_bodies(dir / "bodies.yaml").ok());
  EXPECT_FALSE(open_recording((dir.path / "nothing").string()).ok());
}

TEST(Tum, TrajectoryAndListsAndAssociation) {
  TempDir dir("tum");
  write_text(dir / "groundtruth.txt",
             "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
             "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
             "1305031102.1858 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n");
  auto poses = read_tum_trajectory(dir / "groundtruth.txt");
  ASSERT_TRUE(poses.ok()) << poses.message();
  ASSERT_EQ(poses->size(), 2u);
  EXPECT_NEAR(poses->at(0).pose.translation().z(), 1.6575, 1e-12);
  const Eigen::Quaterniond q(poses->at(0).pose.linear());
  EXPECT_NEAR(std::abs(q.w()), 0.3248, 1e-3);
  ASSERT_TRUE(write_tum_trajectory(dir / "out.txt", *poses).ok());
  auto back = read_tum_trajectory(dir / "out.txt");
  ASSERT_TRUE(back.ok());
  EXPECT_LT((back->at(1).pose.matrix() - poses->at(1).pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);

  write_text(dir / "bad.txt", "1.0 1 2 3 0 0 0\n");
  auto bad = read_tum_trajectory(dir / "bad.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("bad.txt:1"), std::string::npos);
  write_text(dir / "bad.txt", "1.0 1 2 3 0 0 0 2\n");
  EXPECT_FALSE(read_tum_trajectory(dir / "bad.txt").ok());  // not a unit quaternion

  write_text(dir / "rgb.txt",
             "# color images\n1305031102.175304 rgb/1305031102.175304.png\n"
             "1305031102.211214 rgb/1305031102.211214.png\n");
  auto rgb = read_tum_list(dir / "rgb.txt");
  ASSERT_TRUE(rgb.ok()) << rgb.message();
  EXPECT_EQ(rgb->at(1).file, "rgb/1305031102.211214.png");

  const auto pairs = associate({1.00, 1.033, 1.066, 1.20}, {0.99, 1.02, 1.03, 1.07}, 0.02);
  const std::vector<std::pair<std::size_t, std::size_t>> expected{{0, 0}, {1, 2}, {2, 3}};
  EXPECT_EQ(pairs, expected);
}

TEST(DepthImages, Png16AtTumScaleAndFloatTiff) {
  TempDir dir("depth");
  DepthImage depth(4, 3);
  for (std::size_t i = 0; i < depth.metres.size(); ++i)
    depth.metres[i] = 0.5f + 0.25f * static_cast<float>(i);
  depth.metres[5] = std::nanf("");
  ASSERT_TRUE(write_depth_png16(dir / "d.png", depth, kTumDepthCountsPerMetre).ok());
  auto back = read_depth_png16(dir / "d.png", kTumDepthCountsPerMetre);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(std::isnan(back->metres[5]));  // 0 counts: no measurement
  EXPECT_FLOAT_EQ(back->metres[3], 1.25f);
  // 14 m does not fit 16 bits at 5000 counts per metre.
  depth.metres[0] = 14.0f;
  EXPECT_FALSE(write_depth_png16(dir / "e.png", depth, kTumDepthCountsPerMetre).ok());
  ASSERT_TRUE(write_depth_tiff(dir / "r.tiff", depth).ok());
  auto range = read_depth_tiff(dir / "r.tiff");
  ASSERT_TRUE(range.ok()) << range.message();
  EXPECT_EQ(range->metres[0], 14.0f);
  EXPECT_TRUE(std::isnan(range->metres[5]));
  cv::imwrite(dir / "eight.png", cv::Mat(3, 4, CV_8UC1, cv::Scalar(9)));
  auto eight = read_depth_png16(dir / "eight.png", 1000);
  ASSERT_FALSE(eight.ok());
  EXPECT_NE(eight.message().find("16-bit"), std::string::npos);
  EXPECT_FALSE(read_depth_png16(dir / "missing.png", 1000).ok());
}

}  // namespace
}  // namespace stepmap
