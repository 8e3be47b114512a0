#pragma once
// The robot's body as oriented boxes, from its kinematic chain and joint angles: pelvis, torso,
// head (and its markers), thighs, shins and feet. The simulator draws these into the traced scene
// (so head sensors see the robot's own legs and feet, as a real robot's do), and the depth path
// drops the points inside them (the body filter), from the encoders and the head's mocap pose.
#include <array>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "stepmap/base/result.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"

namespace stepmap {

struct BodyBox {
  Pose T_world_box = Pose::Identity();  // the box's centre and axes
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  bool marker = false;  // a dark head marker rather than the body
};

std::vector<BodyBox> robot_body_boxes(const RobotModel& robot, const Pose& T_world_pelvis,
                                      const LegAngles& left, const LegAngles& right);

// The joint angles of robot.csv at time t, linearly interpolated between its states (the first
// 6 joints are the left leg's, the next 6 the right's, as core/kinematics.h names them), and the
// support foot of the nearer state. Errors when t lies outside the log or the log lacks a joint.
struct LogSample {
  std::array<LegAngles, 2> legs{};  // left, right
  bool left_support = true;
};
Result<LogSample> leg_angles_from_log(const RobotLog& log, double t);

// The body at time t as a recording knows it: the joint angles of robot.csv (linearly
// interpolated between its states; the first 6 joints are the left leg's, the next 6 the right's,
// as core/kinematics.h names them) and the head's pose (the head's mocap body, whose frame is the
// chain's head frame), the pelvis placed under the head through the chain. Errors when t lies
// outside the log or the log lacks the leg joints.
Result<std::vector<BodyBox>> body_from_log(const RobotModel& robot, const RobotLog& log,
                                           const Pose& T_world_head, double t);

// Whether the segment from `camera` to the floor point (x, y, 0) meets a box grown by `margin`;
// boxes that hold the camera (the head it is mounted on) are left out. The camera path's warp
// leaves such floor unwritten (it shows the robot), and the clock-offset estimate leaves it out.
bool line_of_sight_blocked(const Eigen::Vector3d& camera, double x, double y,
                           std::span<const BodyBox> boxes, double margin);

}  // namespace stepmap
