#pragma once
// Random inputs of the ground-plane warp (shaders/warp_ground.comp): a camera with random
// intrinsics and distortion, a pose that looks down at the floor, a grid around what it sees, a
// random image. The same seed gives the same case everywhere (prng.h).
#include <cmath>

#include "stepmap/conformance/prng.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::conformance {

struct WarpCase {
  CameraModel camera;
  Pose T_world_cam;
  GridSpec grid;
  ImageRGB8 image;
};

// Camera orientation from heading (about +z), depression below the horizon, and roll about the
// optical axis: the optical frame of a camera looking along +x, then rotated.
inline Pose camera_pose(const Eigen::Vector3d& centre, double yaw, double depression, double roll) {
  // Optical frame looking along world +x, level: x_cam = -y_world, y_cam = -z_world, z_cam = x.
  Eigen::Matrix3d level;
  level.col(0) = Eigen::Vector3d(0, -1, 0);
  level.col(1) = Eigen::Vector3d(0, 0, -1);
  level.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(depression, Eigen::Vector3d::UnitY()).toRotationMatrix() * level *
      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = centre;
  return T;
}

inline WarpCase random_warp_case(Prng& rng, std::uint32_t grid_w, std::uint32_t grid_h,
                                 double grid_fraction) {
  WarpCase c;
  CameraModel& cam = c.camera;
  cam.width = 64 + rng.below(800);
  cam.height = 48 + rng.below(600);
  cam.fx = cam.width * rng.uniform(0.5, 1.4);
  cam.fy = cam.fx * rng.uniform(0.95, 1.05);
  cam.cx = cam.width * rng.uniform(0.45, 0.55) - 0.5;
  cam.cy = cam.height * rng.uniform(0.45, 0.55) - 0.5;
  Distortion& d = cam.distortion;
  d.k1 = rng.uniform(-0.4, 0.2);
  d.k2 = rng.uniform(-0.1, 0.2);
  d.p1 = rng.uniform(-0.002, 0.002);
  d.p2 = rng.uniform(-0.002, 0.002);
  d.k3 = rng.uniform(-0.05, 0.05);
  if (rng.uniform() < 0.3) {  // rational model now and then
    d.k4 = rng.uniform(0.0, 0.3);
    d.k5 = rng.uniform(-0.05, 0.05);
    d.k6 = rng.uniform(0.0, 0.05);
  }
  const double height = rng.uniform(0.4, 2.5);
  const double depression = rng.uniform(0.45, 1.55);  // 26 to 89 degrees below the horizon
  const double yaw = rng.uniform(-M_PI, M_PI);
  const Eigen::Vector3d centre(rng.uniform(-3, 3), rng.uniform(-3, 3), height);
  c.T_world_cam = camera_pose(centre, yaw, depression, rng.uniform(-0.2, 0.2));
  // The grid centred where the optical axis meets the floor, sized to a fraction of the
  // distance so a good part of it is in view.
  const Eigen::Vector3d axis = c.T_world_cam.linear().col(2);
  const double t = -height / axis.z();
  const Eigen::Vector3d hit = centre + t * axis;
  const double side = t * grid_fraction;
  const double res = side / std::max(grid_w, grid_h);
  c.grid =
      GridSpec{hit.x() - 0.5 * res * grid_w, hit.y() - 0.5 * res * grid_h, res, grid_w, grid_h};
  c.image = ImageRGB8(cam.width, cam.height);
  for (auto& b : c.image.pixels) b = rng.byte();
  return c;
}

}  // namespace stepmap::conformance
