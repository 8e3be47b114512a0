#include "stepmap/core/robot_body.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace stepmap {

std::vector<BodyBox> robot_body_boxes(const RobotModel& robot, const Pose& T_world_pelvis,
                                      const LegAngles& left, const LegAngles& right) {
  const KinematicChain& c = robot.chain;
  std::vector<BodyBox> boxes;
  auto at = [&](const Pose& T_pelvis_frame, const Eigen::Vector3d& offset,
                const Eigen::Vector3d& size) {
    Pose T = T_world_pelvis * T_pelvis_frame;
    T.translation() += T.linear() * offset;
    boxes.push_back({T, size});
  };
  const double w = c.limb_width;
  for (bool is_left : {true, false}) {
    const LegFrames f = leg_forward(c, is_left, is_left ? left : right);
    // Links shortened a little at their joints so neighbouring boxes do not overlap much.
    at(f.hip, Eigen::Vector3d(0, 0, -c.thigh / 2), Eigen::Vector3d(w, w, 0.9 * c.thigh));
    at(f.knee, Eigen::Vector3d(0, 0, -c.shin / 2), Eigen::Vector3d(0.9 * w, 0.9 * w, 0.9 * c.shin));
    at(f.sole, Eigen::Vector3d(0, 0, c.ankle_height / 2),
       Eigen::Vector3d(robot.foot_length, robot.foot_width, c.ankle_height));
  }
  at(Pose::Identity(), Eigen::Vector3d(0, 0, 0), c.pelvis_size);
  at(Pose::Identity(), Eigen::Vector3d(0, 0, c.pelvis_size.z() / 2 + c.torso_size.z() / 2),
     c.torso_size);
  at(pelvis_to_head(c), Eigen::Vector3d::Zero(), c.head_size);
  for (const KinematicChain::HeadMarker& m : c.head_markers) {
    at(pelvis_to_head(c), m.centre, Eigen::Vector3d(m.size.x(), m.size.y(), c.marker_thickness));
    boxes.back().marker = true;
  }
  return boxes;
}

Result<LogSample> leg_angles_from_log(const RobotLog& log, double t) {
  if (log.states.empty()) return make_error("robot.csv has no states");
  const std::vector<std::string> names = joint_names();
  std::vector<std::size_t> column(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto it = std::find(log.joint_names.begin(), log.joint_names.end(), names[j]);
    if (it == log.joint_names.end()) return make_error("robot.csv has no joint " + names[j]);
    column[j] = static_cast<std::size_t>(it - log.joint_names.begin());
  }
  const auto& states = log.states;
  // A stamp just outside the log (a sensor frame before its first state, on a clock a few ms
  // apart) takes the nearest state, within one state interval.
  const double slack = states.size() > 1 ? states[1].t - states[0].t : 0.0;
  if (t < states.front().t && t >= states.front().t - slack) t = states.front().t;
  if (t > states.back().t && t <= states.back().t + slack) t = states.back().t;
  if (!(t >= states.front().t && t <= states.back().t)) {
    return make_error("t = " + std::to_string(t) + " s lies outside robot.csv (" +
                      std::to_string(states.front().t) + " .. " + std::to_string(states.back().t) +
                      " s)");
  }
  const auto after = std::lower_bound(states.begin(), states.end(), t,
                                      [](const RobotState& s, double v) { return s.t < v; });
  const RobotState& b = *after;
  const RobotState& a = after == states.begin() ? b : *(after - 1);
  const double span = b.t - a.t;
  const double w = span > 0 ? (t - a.t) / span : 0.0;
  LogSample sample;
  sample.left_support = (w < 0.5 ? a : b).left_support;
  for (std::size_t j = 0; j < 12; ++j) {
    const std::size_t c = column[j];
    if (c >= a.joints.size() || c >= b.joints.size()) return make_error("a short robot.csv row");
    const double q = (1 - w) * a.joints[c] + w * b.joints[c];
    sample.legs[j / 6][j % 6] = q;
  }
  return sample;
}

Result<std::vector<BodyBox>> body_from_log(const RobotModel& robot, const RobotLog& log,
                                           const Pose& T_world_head, double t) {
  auto sample = leg_angles_from_log(log, t);
  if (!sample) return make_error("body: " + sample.message());
  const Pose T_world_pelvis = T_world_head * pelvis_to_head(robot.chain).inverse();
  return robot_body_boxes(robot, T_world_pelvis, sample->legs[0], sample->legs[1]);
}

bool line_of_sight_blocked(const Eigen::Vector3d& camera, double x, double y,
                           std::span<const BodyBox> boxes, double margin) {
  for (const BodyBox& b : boxes) {
    const Pose T_box_world = b.T_world_box.inverse();
    const Eigen::Vector3d c = T_box_world * camera;
    const Eigen::Vector3d d = T_box_world * Eigen::Vector3d(x, y, 0.0) - c;
    const Eigen::Vector3d h = b.size / 2 + Eigen::Vector3d::Constant(margin);
    if ((c.cwiseAbs() - h).maxCoeff() < 0) continue;  // the box the camera looks out of
    double t0 = 0, t1 = 1;
    bool miss = false;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        miss = miss || std::abs(c[a]) >= h[a];
      } else {
        const double ta = (-h[a] - c[a]) / d[a], tb = (h[a] - c[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
    }
    if (!miss && t0 < t1) return true;
  }
  return false;
}

}  // namespace stepmap
