// The clock-offset estimate on frames rendered here from a textured floor, seen by a camera that
// sways and bobs as a walking head does: it recovers the offset that was put in, says how sure
// it is, and refuses a camera that does not move, frames of the wrong size and a search whose
// minimum lies at its end.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stepmap/localize/clock_offset.h"

namespace stepmap {
namespace {

using localize::ClockOffsetOptions;
using localize::estimate_clock_offset;
using localize::OffsetFrame;

constexpr double kTwoPi = 2 * std::numbers::pi;

CameraModel small_camera() {
  CameraModel c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 120;
  c.cx = 79.5;
  c.cy = 59.5;
  c.distortion.k1 = -0.05;
  c.distortion.k2 = 0.01;
  return c;
}

// The head at true time t: walking along +x at 0.15 m/s, swaying sideways with the step cycle
// (0.8 s), bobbing twice per cycle, yawing with the sway; the camera pitched 60 degrees down.
Pose head_camera_at(double t, bool moving) {
  const double s = moving ? 1.0 : 0.0;
  const double x = s * 0.15 * t, y = s * 0.03 * std::sin(kTwoPi * t / 0.8);
  const double z = 1.2 + s * 0.01 * std::sin(kTwoPi * t / 0.4);
  const double yaw = s * 0.05 * std::sin(kTwoPi * t / 0.8 + 0.4);
  // Optical frame looking along world +x: x_cam = -y_world, y_cam = -z_world, z_cam = x_world.
  Eigen::Matrix3d base;
  base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base *
      Eigen::AngleAxisd(-60.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// A smooth colour pattern on the floor (every point has a gradient), with a few sharp tiles.
std::array<double, 3> floor_colour(double X, double Y) {
  const bool tile = std::fmod(std::floor(X / 0.3) + std::floor(Y / 0.3), 3.0) == 0;
  return {128 + 70 * std::sin(7 * X) * std::cos(5 * Y) + (tile ? 40 : 0),
          128 + 70 * std::sin(3 * X + 4 * Y + 1), 128 + 70 * std::cos(9 * Y - 2 * X)};
}

ImageRGB8 render(const CameraModel& camera, const Pose& T_world_cam) {
  ImageRGB8 image(camera.width, camera.height);
  for (std::uint32_t v = 0; v < camera.height; ++v) {
    for (std::uint32_t u = 0; u < camera.width; ++u) {
      double x = 0, y = 0;
      undistort_normalized(camera.distortion, (u - camera.cx) / camera.fx,
                           (v - camera.cy) / camera.fy, x, y);
      const Eigen::Vector3d d = T_world_cam.linear() * Eigen::Vector3d(x, y, 1);
      std::array<double, 3> c{90, 110, 160};  // sky: the pattern ends at the horizon
      if (d.z() < -1e-6) {
        const Eigen::Vector3d hit =
            T_world_cam.translation() - T_world_cam.translation().z() / d.z() * d;
        c = floor_colour(hit.x(), hit.y());
      }
      for (int k = 0; k < 3; ++k) {
        image.at(u, v)[k] = static_cast<std::uint8_t>(std::clamp(std::lround(c[k]), 0L, 255L));
      }
    }
  }
  return image;
}

struct Recording {
  std::vector<ImageRGB8> images;
  std::vector<OffsetFrame> frames;
};

// 15 Hz frames over `seconds`; the sensor stamps each frame at true time + clock_offset, the mocap
// at true time + latency, so t_mocap = t_sensor + (latency - clock_offset).
Recording record(const CameraModel& camera, double seconds, double clock_offset, bool moving) {
  Recording r;
  for (int k = 0; k * (1 / 15.0) < seconds; ++k) {
    const double t = 0.5 + k / 15.0;
    r.images.push_back(render(camera, head_camera_at(t, moving)));
    OffsetFrame f;
    f.stamp = t + clock_offset;
    r.frames.push_back(f);
  }
  for (std::size_t k = 0; k < r.frames.size(); ++k) r.frames[k].image = r.images[k];
  return r;
}

localize::CameraPoseAt mocap_track(double latency, bool moving) {
  return [=](double t_mocap) -> Result<Pose> {
    if (t_mocap < 0 || t_mocap > 10) return make_error("outside the track");
    return head_camera_at(t_mocap - latency, moving);
  };
}

TEST(ClockOffset, RecoversTheOffsetOfASwayingCamera) {
  const CameraModel camera = small_camera();
  const double latency = 0.008, clock_offset = -0.0113;  // as the simulator's head camera
  const Recording r = record(camera, 3.0, clock_offset, true);
  auto e = estimate_clock_offset(camera, r.frames, mocap_track(latency, true));
  ASSERT_TRUE(e.ok()) << e.message();
  const double truth = latency - clock_offset;
  std::printf("estimate %.3f ms +- %.3f ms (truth %.3f ms), %zu pairs, %zu points, %zu dropped\n",
              1e3 * e->offset_s, 1e3 * e->sigma_s, 1e3 * truth, e->pairs, e->points,
              e->dropped_points);
  // Noise-free frames: the only error is the bilinear sampling's, well under the fine step.
  EXPECT_NEAR(e->offset_s, truth, 0.0005);
  EXPECT_GT(e->sigma_s, 0.0);
  EXPECT_LT(e->sigma_s, 0.001);
  EXPECT_GT(e->pairs, 100u);
  // The curve is smallest near the truth and grows away from it on both sides.
  const auto lowest = std::min_element(e->coarse_cost.begin(), e->coarse_cost.end());
  EXPECT_LT(*lowest, e->coarse_cost.front());
  EXPECT_LT(*lowest, e->coarse_cost.back());
  // A search centred elsewhere finds the same offset.
  ClockOffsetOptions shifted;
  shifted.centre_s = 0.03;
  shifted.half_range_s = 0.06;
  auto again = estimate_clock_offset(camera, r.frames, mocap_track(latency, true), shifted);
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_NEAR(again->offset_s, truth, 0.0005);
}

TEST(ClockOffset, RefusesWhatCannotTellTheOffset) {
  const CameraModel camera = small_camera();
  // A camera that does not move: every offset gives the same poses.
  const Recording still = record(camera, 1.0, 0.0, false);
  auto e = estimate_clock_offset(camera, still.frames, mocap_track(0.01, false));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("did not move"), std::string::npos) << e.message();
  // The truth (about 40 ms) outside a search of 0 +- 20 ms: the minimum is at its end.
  const Recording r = record(camera, 1.5, -0.03, true);
  ClockOffsetOptions narrow;
  narrow.half_range_s = 0.02;
  e = estimate_clock_offset(camera, r.frames, mocap_track(0.01, true), narrow);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("end of the search"), std::string::npos) << e.message();
  // Frames of another size than the camera's.
  CameraModel other = camera;
  other.width = 200;
  e = estimate_clock_offset(other, r.frames, mocap_track(0.01, true));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("160x120"), std::string::npos) << e.message();
  // A track that covers none of the frames.
  e = estimate_clock_offset(camera, r.frames,
                            [](double) -> Result<Pose> { return make_error("no mocap"); });
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("mocap track"), std::string::npos) << e.message();
  // One frame.
  e = estimate_clock_offset(camera, std::span(r.frames).first(1), mocap_track(0.01, true));
  ASSERT_FALSE(e.ok());
}

}  // namespace
}  // namespace stepmap
