#pragma once
// Footsteps and stances. A foot pose is its sole centre (x, y) on the floor and heading theta;
// a stance is the support foot and both feet's poses (DESIGN.md, Conventions/Robots).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "stepmap/base/result.h"
#include "stepmap/core/robot_model.h"

namespace stepmap::planner {

enum class Foot : std::uint8_t { Left = 0, Right = 1 };
inline Foot other(Foot f) {
  return f == Foot::Left ? Foot::Right : Foot::Left;
}
inline const char* to_string(Foot f) {
  return f == Foot::Left ? "left" : "right";
}

struct FootPose {
  double x = 0, y = 0, theta = 0;
};

struct Footstep {
  Foot foot = Foot::Left;
  FootPose pose;
  double z = 0;  // height of the sole centre above the floor
};

struct Stance {
  Foot support = Foot::Left;
  FootPose left, right;
  double left_z = 0, right_z = 0;

  const FootPose& foot(Foot f) const { return f == Foot::Left ? left : right; }
  FootPose& foot(Foot f) { return f == Foot::Left ? left : right; }
  double& z(Foot f) { return f == Foot::Left ? left_z : right_z; }
  double z(Foot f) const { return f == Foot::Left ? left_z : right_z; }
};

double wrap_angle(double a);

// Both feet at the nominal width about a midpoint, heading theta.
Stance stance_at(double x, double y, double theta, Foot support, double stance_width);

// The stance once `step` is taken: its foot, where it landed, becomes the support.
inline void take_step(Stance& s, const Footstep& step) {
  s.support = step.foot;
  s.foot(step.foot) = step.pose;
  s.z(step.foot) = step.z;
}

// Where the robot stands after taking `steps` from `start`.
Stance stance_after(const Stance& start, std::span<const Footstep> steps);

// "x,y,theta[,left|right]" (the midpoint; left support by default).
Result<Stance> parse_stance(std::string_view text, double stance_width);

// Where the swing foot lands when `step` is taken from `support` standing on `support_side`.
FootPose apply_step(const FootPose& support, Foot support_side, const StepDelta& step);
// The same with the support's cos and sin of theta given (the search applies every library step
// to one support foot).
FootPose apply_step(const FootPose& support, Foot support_side, const StepDelta& step,
                    double cos_theta, double sin_theta);

}  // namespace stepmap::planner
