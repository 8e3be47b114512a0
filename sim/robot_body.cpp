#include "sim/robot_body.h"

namespace stepmap::sim {

std::vector<OrientedBox> robot_body_boxes(const RobotModel& robot, const Pose& T_world_pelvis,
                                          const LegAngles& left, const LegAngles& right) {
  const KinematicChain& c = robot.chain;
  std::vector<OrientedBox> boxes;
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
    at(pelvis_to_head(c), m.centre, Eigen::Vector3d(m.size.x(), m.size.y(), 0.002));
    boxes.back().marker = true;
  }
  return boxes;
}

}  // namespace stepmap::sim
