#pragma once
// The robot's body as boxes, from its kinematic chain and joint angles: pelvis, torso, head,
// thighs, shins and feet. Drawn into the traced scene, so head sensors see the robot's own legs
// and feet as a real robot's do.
#include <vector>

#include "core/kinematics.h"
#include "core/robot_model.h"
#include "sim/tracer.h"

namespace stepmap::sim {

std::vector<OrientedBox> robot_body_boxes(const RobotModel& robot, const Pose& T_world_pelvis,
                                          const LegAngles& left, const LegAngles& right);

}  // namespace stepmap::sim
