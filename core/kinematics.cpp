#include "stepmap/core/kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stepmap {

namespace {

Eigen::Matrix3d rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Pose frame(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.linear() = r;
  p.translation() = t;
  return p;
}

}  // namespace

std::vector<std::string> joint_names() {
  std::vector<std::string> names;
  for (const char* side : {"l_", "r_"}) {
    for (const char* j : kLegJoints) names.push_back(std::string(side) + j);
  }
  return names;
}

KinematicChain hrp2_chain() {
  return KinematicChain{};
}

KinematicChain nao_chain() {
  KinematicChain c;
  c.hip_width = 0.10;
  c.thigh = 0.100;
  c.shin = 0.1029;
  c.ankle_height = 0.04519;
  c.pelvis_height = 0.225;
  c.pelvis_to_head = Eigen::Vector3d(0.0, 0.0, 0.255);
  c.limb_width = 0.05;
  c.pelvis_size = Eigen::Vector3d(0.08, 0.14, 0.06);
  c.torso_size = Eigen::Vector3d(0.10, 0.14, 0.16);
  c.head_size = Eigen::Vector3d(0.11, 0.13, 0.11);
  // Three dark markers on the crown, an isosceles triangle pointing forward (the front one tells
  // the heading), lying 1 mm above the head's top face.
  const double top = c.head_size.z() / 2 + 0.001;
  c.head_markers = {{Eigen::Vector3d(0.035, 0.0, top), Eigen::Vector2d(0.025, 0.040)},
                    {Eigen::Vector3d(-0.030, 0.040, top), Eigen::Vector2d(0.030, 0.020)},
                    {Eigen::Vector3d(-0.030, -0.040, top), Eigen::Vector2d(0.030, 0.020)}};
  return c;
}

Eigen::Vector3d hip_in_pelvis(const KinematicChain& chain, bool left) {
  return Eigen::Vector3d(0, (left ? 0.5 : -0.5) * chain.hip_width, 0);
}

Pose pelvis_to_head(const KinematicChain& chain) {
  return frame(Eigen::Matrix3d::Identity(), chain.pelvis_to_head);
}

LegFrames leg_forward(const KinematicChain& c, bool left, const LegAngles& q) {
  LegFrames f;
  f.hip = frame(rz(q[0]) * rx(q[1]) * ry(q[2]), hip_in_pelvis(c, left));
  f.knee = f.hip * frame(ry(q[3]), Eigen::Vector3d(0, 0, -c.thigh));
  f.ankle = f.knee * frame(ry(q[4]) * rx(q[5]), Eigen::Vector3d(0, 0, -c.shin));
  f.sole = f.ankle * frame(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -c.ankle_height));
  return f;
}

Result<LegAngles> leg_inverse(const KinematicChain& c, bool left, const Pose& T_pelvis_sole) {
  // The ankle, then the hip seen from the ankle in the foot frame (Kajita's analytic solution
  // for a yaw-roll-pitch hip, a pitch knee and a pitch-roll ankle).
  const Eigen::Matrix3d R = T_pelvis_sole.linear();
  const Eigen::Vector3d ankle =
      T_pelvis_sole.translation() + R * Eigen::Vector3d(0, 0, c.ankle_height);
  const Eigen::Vector3d r = R.transpose() * (hip_in_pelvis(c, left) - ankle);
  const double C = r.norm();
  const double A = c.thigh, B = c.shin;
  if (C > A + B - 1e-9 || C < std::abs(A - B) + 1e-9) {
    return make_error("leg inverse kinematics: the sole is " + std::to_string(C) +
                      " m from the hip; the leg reaches " + std::to_string(std::abs(A - B)) + ".." +
                      std::to_string(A + B) + " m");
  }
  LegAngles q{};
  const double cos_knee = (A * A + B * B - C * C) / (2 * A * B);
  q[3] =
      std::numbers::pi - std::acos(std::clamp(cos_knee, -1.0, 1.0));  // knee bent forward: positive
  const double alpha = std::asin(std::clamp(A * std::sin(std::numbers::pi - q[3]) / C, -1.0, 1.0));
  q[4] = -std::atan2(r.x(), std::copysign(std::hypot(r.y(), r.z()), r.z())) - alpha;
  q[5] = std::atan2(r.y(), r.z());
  const Eigen::Matrix3d Rh = R * rx(q[5]).transpose() * ry(q[3] + q[4]).transpose();
  q[0] = std::atan2(-Rh(0, 1), Rh(1, 1));
  q[1] = std::atan2(Rh(2, 1), -Rh(0, 1) * std::sin(q[0]) + Rh(1, 1) * std::cos(q[0]));
  q[2] = std::atan2(-Rh(2, 0), Rh(2, 2));
  for (double a : q) {
    if (!(std::abs(a) <= c.joint_limit))
      return make_error("leg inverse kinematics: a joint is beyond its limit");
  }
  return q;
}

}  // namespace stepmap
