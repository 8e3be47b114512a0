#pragma once
// What the planner knows of a biped (DESIGN.md, Conventions/Robots): foot size with the sole
// centre as reference point, nominal stance width, the step library, step-over clearance, step-up
// and step-down limits, how flat a foothold must be, and the step cycle. The kinematic chain joins
// this description with the localization work; the planner does not need it.
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/kinematics.h"

namespace stepmap {

// A step of the library: where the swing foot lands in the support foot's frame (x forward, y to
// the left, theta about z), written for LEFT support (the right foot swings, so y is negative);
// for right support it is mirrored: (dx, -dy, -dtheta).
struct StepDelta {
  double dx = 0, dy = 0, dtheta = 0;
};

struct RobotModel {
  std::string name;
  double foot_length = 0;          // along the foot's x [m]
  double foot_width = 0;           // along the foot's y [m]
  double stance_width = 0;         // nominal distance between the sole centres [m]
  double step_over_height = 0;     // the highest obstacle a swing may pass over [m]
  double max_step_up = 0;          // [m]
  double max_step_down = 0;        // [m]
  double max_foothold_spread = 0;  // max - min height under one sole [m]
  double step_cycle_s = 0;         // one step [s]: the replanning deadline
  std::vector<StepDelta> steps;    // for left support
  KinematicChain chain;            // legs, torso and head (the simulator and localization)
};

Status validate(const RobotModel& robot);

// "hrp2" (paper 000) or "nao" (paper 001: its ten element steps).
Result<RobotModel> robot_preset(const std::string& name);

// A preset name, or a YAML file with the fields above (`foot: {length, width}`, `steps:` a list
// of [dx, dy, dtheta_deg]; optional `chain: {hip_width, thigh, shin, ankle_height,
// pelvis_height, head_height}`, otherwise HRP-2's proportions scaled to the foot length).
Result<RobotModel> load_robot(const std::string& name_or_path);

// The farthest the swing foot lands from the support foot's centre over the library [m].
double max_step_reach(const RobotModel& robot);

// The step library's bounding box, component by component (left support).
struct StepBox {
  StepDelta lo, hi;
  // Whether a landing (dx, dy, dtheta) lies in the box grown by `xy` in position and `theta` in
  // turn on every side.
  bool contains(double dx, double dy, double dtheta, double xy, double theta) const {
    return dx >= lo.dx - xy && dx <= hi.dx + xy && dy >= lo.dy - xy && dy <= hi.dy + xy &&
           dtheta >= lo.dtheta - theta && dtheta <= hi.dtheta + theta;
  }
};
StepBox step_library_box(const RobotModel& robot);

}  // namespace stepmap
