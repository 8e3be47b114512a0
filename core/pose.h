#pragma once
// Rigid transforms are Eigen::Isometry3d named by what they map (DESIGN.md, Conventions/Poses):
// T_world_cam takes camera (OpenCV optical frame: x right, y down, z forward) coordinates to world
// coordinates (z up, floor at z = 0).
#include <Eigen/Geometry>

#include "stepmap/base/result.h"

namespace stepmap {

using Pose = Eigen::Isometry3d;

// Translation plus unit quaternion (x, y, z, w order in files; Eigen's constructor takes w first).
Pose make_pose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation);

// A camera at `eye` whose optical axis points at `target`, image x axis level with the floor.
// Fails when the axis is (nearly) parallel to world z, where "level" is undefined.
Result<Pose> look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

// A pose turned about world z only (x forward on the floor): feet, a level head, floor objects.
Pose upright_pose(double x, double y, double z, double yaw);
// The floor heading of a pose's x axis.
double yaw_of(const Pose& pose);

// Finite entries, rotation orthonormal with determinant +1 (to 1e-6), last row (0 0 0 1).
Status validate_pose(const Pose& pose, const char* name);

}  // namespace stepmap
