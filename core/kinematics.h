#pragma once
// The legs-to-head kinematic chain of a biped (DESIGN.md, Conventions/Robots): per leg hip yaw,
// hip roll, hip pitch, knee, ankle pitch, ankle roll (HRP-2's and, to this model's precision,
// NAO's leg), a rigid torso from the pelvis to the neck, and the head. Forward kinematics from the
// pelvis pose and the joint angles give every link; the analytic inverse gives the leg angles
// that put a sole at a pose. The simulator draws the body from it; the localization follows the
// legs from the head's mocap pose and the encoder angles in robot.csv.
#include <array>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/pose.h"

namespace stepmap {

struct KinematicChain {
  double hip_width = 0.12;      // between the hip joints [m]
  double thigh = 0.30;          // hip to knee
  double shin = 0.30;           // knee to ankle
  double ankle_height = 0.105;  // ankle joint above the sole
  double pelvis_height = 0.65;  // nominal walking height of the hip joints (knees bent)
  Eigen::Vector3d pelvis_to_head{0.0, 0.0, 0.80};  // head centre in the pelvis frame
  double limb_width = 0.10;                        // drawn thickness of thighs and shins
  Eigen::Vector3d pelvis_size{0.20, 0.30, 0.15};
  Eigen::Vector3d torso_size{0.22, 0.32, 0.45};
  Eigen::Vector3d head_size{0.18, 0.16, 0.20};
  double joint_limit = 2.6;  // |angle| bound for every joint [rad]
  // Dark rectangles on top of the head (paper 001's three markers for the overhead camera):
  // centre in the head frame and size along the head's x and y.
  struct HeadMarker {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector2d size = Eigen::Vector2d::Zero();
  };
  std::vector<HeadMarker> head_markers;
  double marker_thickness = 0.002;  // the visible face lies this much above the centre, halved
};

// Joint order in a leg and in robot.csv: left leg then right leg.
inline constexpr std::array<const char*, 6> kLegJoints{"hip_yaw", "hip_roll",    "hip_pitch",
                                                       "knee",    "ankle_pitch", "ankle_roll"};
using LegAngles = std::array<double, 6>;
std::vector<std::string> joint_names();  // "l_hip_yaw", ..., "r_ankle_roll"

KinematicChain hrp2_chain();
KinematicChain nao_chain();

// The hip joint of a leg in the pelvis frame (x forward, y left, z up).
Eigen::Vector3d hip_in_pelvis(const KinematicChain& chain, bool left);

// Frames along one leg for given angles: thigh (at the hip), shin (at the knee), foot (at the
// ankle), and the sole (ankle_height below the ankle), all as T_pelvis_X.
struct LegFrames {
  Pose hip, knee, ankle, sole;
};
LegFrames leg_forward(const KinematicChain& chain, bool left, const LegAngles& q);

// The angles that put the sole at T_pelvis_sole; an error when the sole is out of reach.
Result<LegAngles> leg_inverse(const KinematicChain& chain, bool left, const Pose& T_pelvis_sole);

Pose pelvis_to_head(const KinematicChain& chain);

}  // namespace stepmap
