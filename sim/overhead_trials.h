#pragma once
// Paper 001's localization trials: the NAO walking under the ceiling camera from a random start
// and heading, seen just after a footstep-gesture transition (the frame falls a few tens of ms
// after the landing, so the head's height varies with the gait's bob). Each trial gives the
// rendered overhead image, the joint angles the encoders report (the truth minus the hidden
// compliance, sim/walk.h) and the true head and foot poses to score against.
#include <array>
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/core/image.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap::sim {

struct OverheadTrialOptions {
  double noise_sigma = 2.0;   // grey levels
  double max_delay_s = 0.04;  // the frame is taken 0 .. this long after the landing
  double start_half_x = 0.6, start_half_y = 0.45;  // start positions around the camera's nadir
};

struct OverheadTrial {
  std::uint64_t seed = 0;
  bool left_support = true;  // the foot that has just landed and now carries the robot
  double t = 0;              // the frame's time on the walk's clock [s]
  ImageRGB8 image;
  std::array<LegAngles, 2> encoders{};   // left, right leg: what robot.csv would report
  Pose T_world_head = Pose::Identity();  // truth
  Pose left_foot = Pose::Identity(), right_foot = Pose::Identity();  // truth, sole centres
};

// `rays` are the overhead camera's (make_camera_rays of its model, with supersampling);
// `T_world_cam` its true pose. The same seed gives the same trial.
Result<OverheadTrial> overhead_trial(const Scene& scene, const RobotModel& robot,
                                     const CameraRays& rays, const Pose& T_world_cam,
                                     std::uint64_t seed, bool left_support,
                                     const OverheadTrialOptions& options = {});

}  // namespace stepmap::sim
