// The mounting refinement on exact data: outlines of a floor rectangle projected through a known
// mounting, seen from a moving, turning head. From a mounting 2 cm and 2 degrees off, the fit
// returns the true one; outline points covered by something (inside the rectangle, all on one
// side) do not pull it; the outline of a blob in an image is its outer edge. Refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stepmap/localize/mounting.h"

namespace stepmap {
namespace {

using localize::MountingFrame;
using localize::MountingOptions;
using localize::refine_mounting;

constexpr double kDeg = std::numbers::pi / 180;

CameraModel camera_model() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.distortion.k1 = -0.1;
  return c;
}

// The head at step k: walking along x, turning slowly, bobbing; the camera 10 cm ahead of it,
// pitched 50 degrees down.
Pose head_at(int k) {
  const double t = k / 15.0;
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.3 * std::sin(t), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() =
      Eigen::Vector3d(0.2 * t - 1.0, 0.1 * std::sin(2 * t), 1.4 + 0.01 * std::sin(5 * t));
  return T;
}

Pose true_mounting() {
  Eigen::Matrix3d base;  // optical frame looking along the head's x
  base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Pose T = Pose::Identity();
  T.linear() = base * Eigen::AngleAxisd(-50 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.10, 0.03, 0.02);
  return T;
}

// The rectangle's edge (its top `height` above the floor) projected into the image, 2 mm apart.
std::vector<Eigen::Vector2d> projected_outline(const CameraModel& camera, const Pose& T_world_cam,
                                               const Pose& T_world_obstacle, double length,
                                               double width, double height) {
  std::vector<Eigen::Vector2d> out;
  const Pose T_cam_world = T_world_cam.inverse();
  const auto add = [&](double x, double y) {
    const Eigen::Vector3d p = T_cam_world * (T_world_obstacle * Eigen::Vector3d(x, y, height));
    if (p.z() <= 0) return;
    double xd = 0, yd = 0;
    distort_normalized(camera.distortion, p.x() / p.z(), p.y() / p.z(), xd, yd);
    const double u = camera.fx * xd + camera.cx, v = camera.fy * yd + camera.cy;
    if (u < 3 || v < 3 || u > camera.width - 4.0 || v > camera.height - 4.0) return;
    out.emplace_back(u, v);
  };
  for (double s = -0.5; s <= 0.5; s += 0.002 / length) {
    add(s * length, -width / 2);
    add(s * length, width / 2);
  }
  for (double s = -0.5; s <= 0.5; s += 0.002 / width) {
    add(-length / 2, s * width);
    add(length / 2, s * width);
  }
  return out;
}

std::vector<MountingFrame> frames_of(const CameraModel& camera, const Pose& mounting,
                                     double height) {
  std::vector<MountingFrame> frames;
  for (int k = 0; k < 40; ++k) {
    MountingFrame f;
    f.T_world_body = head_at(k);
    f.T_world_obstacle = Pose::Identity();
    f.T_world_obstacle.linear() =
        Eigen::AngleAxisd(0.4 + 0.01 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    f.T_world_obstacle.translation() = Eigen::Vector3d(0.6, -0.2 + 0.01 * k, 0);
    f.stamp = k / 15.0;
    f.outline =
        projected_outline(camera, f.T_world_body * mounting, f.T_world_obstacle, 0.5, 0.3, height);
    frames.push_back(std::move(f));
  }
  return frames;
}

Pose perturbed(const Pose& T) {
  return T * make_pose(Eigen::Vector3d(0.012, -0.01, 0.014),
                       Eigen::Quaterniond(
                           Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d(1, -1, 2).normalized())));
}

void expect_near_pose(const Pose& a, const Pose& b, double metres, double radians) {
  const Pose d = a.inverse() * b;
  EXPECT_LT(d.translation().norm(), metres);
  EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle(), radians);
}

TEST(Mounting, RecoversTheTrueMountingFromExactOutlines) {
  const CameraModel camera = camera_model();
  const auto frames = frames_of(camera, true_mounting(), 0.003);
  MountingOptions options;
  options.length = 0.5;
  options.width = 0.3;
  options.height = 0.003;
  auto fit = refine_mounting(camera, frames, perturbed(true_mounting()), options);
  ASSERT_TRUE(fit.ok()) << fit.message();
  std::printf("edge rms %.3f mm -> %.5f mm over %zu points, %zu frames\n", 1e3 * fit->rms_before_m,
              1e3 * fit->rms_after_m, fit->points, fit->frames);
  expect_near_pose(fit->T_body_sensor, true_mounting(), 1e-5, 1e-5);
  EXPECT_LT(fit->rms_after_m, 1e-5);
  EXPECT_GT(fit->rms_before_m, 0.005);
  // The mat's thickness matters: taken as lying on the floor, the same outlines put the camera
  // millimetres off.
  options.height = 0;
  auto flat = refine_mounting(camera, frames, true_mounting(), options);
  ASSERT_TRUE(flat.ok()) << flat.message();
  EXPECT_GT((flat->T_body_sensor.translation() - true_mounting().translation()).norm(), 5e-4);
}

TEST(Mounting, CoveredOutlinePointsDoNotPullTheFit) {
  const CameraModel camera = camera_model();
  auto frames = frames_of(camera, true_mounting(), 0.0);
  // In a third of the frames something covers a corner: its outline runs 1-4 cm inside the
  // rectangle there (points of a rectangle 0.42 x 0.22 m, the covered part).
  for (std::size_t f = 0; f < frames.size(); f += 3) {
    const auto inner = projected_outline(camera, frames[f].T_world_body * true_mounting(),
                                         frames[f].T_world_obstacle, 0.42, 0.22, 0.0);
    for (std::size_t i = 0; i < inner.size(); i += 2) frames[f].outline.push_back(inner[i]);
  }
  MountingOptions options;
  options.length = 0.5;
  options.width = 0.3;
  auto fit = refine_mounting(camera, frames, perturbed(true_mounting()), options);
  ASSERT_TRUE(fit.ok()) << fit.message();
  expect_near_pose(fit->T_body_sensor, true_mounting(), 2e-4, 2e-4);
}

TEST(Mounting, OutlineIsTheBlobsOuterEdgeAwayFromOtherClasses) {
  ImageRGB8 image(80, 60);
  std::fill(image.pixels.begin(), image.pixels.end(), std::uint8_t{190});
  const auto paint = [&](int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> c) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) std::copy(c.begin(), c.end(), image.at(x, y));
  };
  paint(20, 10, 49, 39, {212, 116, 29});   // the obstacle
  paint(30, 20, 35, 25, {190, 190, 190});  // a hole: not its outline
  paint(50, 10, 59, 39, {40, 58, 193});    // a blue patch against its right side
  ColourClass orange{"orange", {121, 62, 182}, {149, 90, 210}};
  const Yuv blue_yuv = rgb_to_yuv(40, 58, 193);
  ColourClass blue{
      "blue",
      {static_cast<std::uint8_t>(blue_yuv.y - 10), static_cast<std::uint8_t>(blue_yuv.u - 10),
       static_cast<std::uint8_t>(blue_yuv.v - 10)},
      {static_cast<std::uint8_t>(blue_yuv.y + 10), static_cast<std::uint8_t>(blue_yuv.u + 10),
       static_cast<std::uint8_t>(blue_yuv.v + 10)}};
  const std::vector<ColourClass> classes{orange, blue};
  const auto outline = localize::class_outline(image, orange, classes);
  ASSERT_FALSE(outline.empty());
  for (const Eigen::Vector2d& p : outline) {
    // On the left, top or bottom edge (x = 19.5, y = 9.5 or 39.5), never the hole's, never the
    // side against the blue patch.
    const bool left = p.x() == 19.5, top = p.y() == 9.5, bottom = p.y() == 39.5;
    EXPECT_TRUE(left || top || bottom) << p.transpose();
  }
  // Without the other classes the right side is outline too.
  const auto all = localize::class_outline(image, orange);
  EXPECT_GT(all.size(), outline.size() + 25);
}

TEST(Mounting, Refusals) {
  const CameraModel camera = camera_model();
  MountingOptions options;
  options.length = 0.5;
  options.width = 0.3;
  EXPECT_FALSE(refine_mounting(camera, {}, true_mounting(), options).ok());
  auto frames = frames_of(camera, true_mounting(), 0.0);
  MountingOptions no_size;
  EXPECT_FALSE(refine_mounting(camera, frames, true_mounting(), no_size).ok());
  frames.resize(1);
  frames[0].outline.resize(10);
  auto few = refine_mounting(camera, frames, true_mounting(), options);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.message().find("too few"), std::string::npos) << few.message();
}

}  // namespace
}  // namespace stepmap
