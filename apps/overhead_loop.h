#pragma once
// The world of `stepmap run overhead` as the closed loop (loop/closed_loop.h) meets it: paper
// 001's ceiling camera and depth camera in the simulator, the NAO localized from its head markers
// and encoders, the obstacles from the depth image (Perception); a stance in front of the red
// ball (GoalPolicy); and the experimenter and the keyframes (LoopObserver).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

// The installation: the ceiling camera as calibrated, its true pose (for rendering), the depth
// camera registered to it, and the compliance correction of the feet.
struct OverheadRig {
  localize::OverheadCamera camera;
  Pose T_cam = Pose::Identity(), T_depth = Pose::Identity();
  sim::CameraRays rays, depth_rays;
  CameraCalibration depth_calibration;
  localize::FootCorrection correction;
  GridSpec grid;
  ColourClass target_class;
};

// At every stance change: the simulator renders the overhead colour and depth images; the stance
// comes from the head markers, the encoders and the correction, the target from its colour, the
// obstacle map from the depth image. A frame in which the robot or the target is not found is
// refused.
class OverheadPerception final : public loop::Perception {
 public:
  OverheadPerception(const sim::Scene& scene, const sim::ScriptedWalk& walk,
                     const RobotModel& robot, const OverheadRig& rig, std::uint64_t seed)
      : scene_(scene), walk_(walk), robot_(robot), rig_(rig), seed_(seed) {}
  Result<loop::Percept> perceive(const loop::Tick& tick) override;

  const ImageRGB8& last_image() const { return colour_; }
  // The localized feet's error against the truth, each frame [mm, the two feet's mean].
  const std::vector<double>& foot_errors_mm() const { return foot_errors_mm_; }

 private:
  const sim::Scene& scene_;
  const sim::ScriptedWalk& walk_;
  const RobotModel& robot_;
  const OverheadRig& rig_;
  std::uint64_t seed_;
  ImageRGB8 colour_;
  OccupancyGrid map_;
  std::vector<double> foot_errors_mm_;
};

// Standing in front of the ball, facing it, with room around the feet; set again when the ball
// moves or an obstacle comes too near the goal. Approaches from the robot's side first, then
// turning away from it in 15 degree steps. A new goal drops the plan: it leads elsewhere.
class BallGoal final : public loop::GoalPolicy {
 public:
  explicit BallGoal(const RobotModel& robot) : robot_(robot) {}
  Decision update(const loop::Tick& tick, const loop::Percept& percept, const OccupancyGrid& view,
                  planner::FootstepPlanner& planner) override;

 private:
  const RobotModel& robot_;
  std::optional<Eigen::Vector2d> target_;  // the target position the goal was made for
};

// The experimenter of paper 001's Fig. 13 (the ball moves at the tenth stance change, the box is
// put onto the path 0.35 m ahead at the eighteenth), and every eighth step a keyframe: the
// overhead image with the plan (yellow) and the feet as localized (green).
class OverheadObserver final : public loop::LoopObserver {
 public:
  OverheadObserver(sim::Scene& scene, const sim::ScriptedWalk& walk, const RobotModel& robot,
                   const OverheadRig& rig, const OverheadPerception& perception, std::string out);
  void before_frame(const loop::Tick& tick) override;
  void no_plan(const loop::Tick& tick, const loop::Percept& percept, const std::string& reason,
               const OccupancyGrid& view_occupancy, const HeightMap& view_heights,
               bool first) override;
  void stepped(const loop::Tick& tick, const loop::Percept& percept, const loop::Landing& landing,
               const planner::PlanResult& plan) override;

 private:
  sim::Scene& scene_;
  const sim::ScriptedWalk& walk_;
  const RobotModel& robot_;
  const OverheadRig& rig_;
  const OverheadPerception& perception_;
  std::string out_;
  std::size_t ball_ = 0, box_ = 0;
};

}  // namespace stepmap::apps
