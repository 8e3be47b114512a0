#include "stepmap/core/pose.h"

#include <cmath>
#include <string>

namespace stepmap {

Pose make_pose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation) {
  Pose pose = Pose::Identity();
  pose.linear() = rotation.normalized().toRotationMatrix();
  pose.translation() = translation;
  return pose;
}

Result<Pose> look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 1e-9)) return make_error("look_at: eye and target coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d world_up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d x = z.cross(world_up);  // right: level with the floor
  if (x.norm() < 1e-6) return make_error("look_at: optical axis is vertical, heading undefined");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // down in the image
  Pose pose = Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

Status validate_pose(const Pose& pose, const char* name) {
  if (!pose.matrix().allFinite())
    return make_error(std::string(name) + ": pose has non-finite entries");
  const Eigen::Matrix3d r = pose.linear();
  const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-6 || std::abs(r.determinant() - 1.0) > 1e-6) {
    return make_error(std::string(name) +
                      ": rotation is not orthonormal with determinant +1 (error " +
                      std::to_string(orth) + ")");
  }
  const Eigen::RowVector4d last = pose.matrix().row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) {
    return make_error(std::string(name) + ": last row of the transform is not (0 0 0 1)");
  }
  return ok_status();
}

Pose upright_pose(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

double yaw_of(const Pose& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

}  // namespace stepmap
