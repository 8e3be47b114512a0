#pragma once
// A scripted biped walk: footsteps along a path of waypoints at the robot's nominal stance width
// and a fixed step length, one step per step cycle, and the head following them with the lateral
// sway (towards the support foot, at half the step frequency) and the vertical bob (at the step
// frequency) of a walking biped. Sensors on the head therefore move as on a real walking robot.
#include <array>
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/scene.h"

namespace stepmap::sim {

struct WalkParameters {
  double step_length = 0.20;  // m per step (a foot moves twice this)
  double sway = 0.03;         // lateral amplitude [m]
  double bob = 0.01;          // vertical amplitude [m]
};
// hrp2: 0.20 m steps; nao: 0.05 m steps (heights come from the robot's kinematic chain).
WalkParameters walk_parameters_for(const RobotModel& robot);

// A head-mounted sensor's optical frame in the head frame: its optical axis along the head's x
// pitched down by `pitch`, image x to the head's right, at `offset`.
Pose head_sensor_pose(const Eigen::Vector3d& offset, double pitch);

struct Footstep {
  double t = 0;  // when this foot lands [s]
  bool left = true;
  double x = 0, y = 0, yaw = 0;  // sole centre
};

// The robot's hidden joint compliance: deflections under load that the body has and its encoders
// do not report (robot.csv carries the true angles minus these), in robot.csv's joint order.
// Mostly systematic, as a real robot's gear and structure compliance is: the support leg sags in
// hip and ankle roll (mirrored for the other support) and gives a little in yaw, pitch and knee;
// plus a small per-unit part drawn from the seed (at most 0.08 degrees per joint). Localization
// that calibrates a correction on some trials can remove the systematic part, not the rest.
std::array<double, 12> hidden_compliance(std::uint64_t seed, bool left_support);

class ScriptedWalk;

// The legs at t: their true angles (what the simulator draws) and what the encoders report
// (the truth minus hidden_compliance for the support foot), left leg first.
struct LegReadings {
  std::array<LegAngles, 2> truth{}, encoders{};
};
Result<LegReadings> leg_readings(const ScriptedWalk& walk, double t, std::uint64_t seed,
                                 bool left_support);

class ScriptedWalk {
 public:
  static Result<ScriptedWalk> plan(const Scene& scene, const RobotModel& robot,
                                   const WalkParameters& parameters);
  // A robot executing footsteps as they are decided: it starts standing, both soles down at
  // t = 0 at the nominal width about (x, y) heading yaw, and each add_step() lands one step cycle
  // after the last landing (or after `at`, if later: the robot stood still meanwhile).
  static ScriptedWalk standing(const RobotModel& robot, const WalkParameters& parameters, double x,
                               double y, double yaw);
  void add_step(bool left, double x, double y, double yaw, double at = 0);
  double last_landing() const { return steps_.empty() ? 0 : steps_.back().t; }

  // T_world_pelvis (between the hip joints; x forward, y left, z up) and T_world_head (the
  // head's centre, through the rigid torso).
  Pose pelvis_at(double t) const;
  Pose head_at(double t) const;
  // The leg's joint angles at t (inverse kinematics of the sole from the pelvis).
  Result<LegAngles> leg_angles_at(double t, bool left) const;
  const KinematicChain& chain() const { return chain_; }
  double head_height() const { return chain_.pelvis_height + chain_.pelvis_to_head.z(); }
  // Which foot supports the robot at t (the other is swinging, or both stand at the ends).
  bool left_support_at(double t) const;
  // Both soles' poses at t (the swing foot interpolated along its step with a lift).
  Pose foot_at(double t, bool left) const;
  double duration() const { return steps_.empty() ? 0 : steps_.back().t + cycle_; }
  const std::vector<Footstep>& steps() const { return steps_; }

 private:
  std::vector<Footstep> steps_;  // alternating feet; the first two are the initial stance
  double cycle_ = 0.8;
  double stance_width_ = 0.19;
  WalkParameters parameters_;
  KinematicChain chain_;
};

}  // namespace stepmap::sim
