#pragma once
// The world of `stepmap demo` as the closed loop (loop/closed_loop.h) meets it: the HRP-2's head
// sensors in the simulator and the maps they build (Perception), the mocap-tracked goal
// (GoalPolicy), and the experimenter and the pictures (LoopObserver). Only the scoring reads the
// simulator's truth.
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/apps/demo_pictures.h"
#include "stepmap/apps/demo_scoring.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/rigid_body.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/walk.h"

namespace stepmap::apps {

// The depth sensor's interval: beyond 3 m its noise (growing with the square of the range) makes
// floor cells look uneven to the foothold test.
constexpr float kDepthFar = 3.0f;

// Paper 000's sensors: a head camera and a range sensor, 60 degrees down, each on its mocap body
// on the head, and the goal's mocap body.
struct DemoRig {
  bool tof = false;  // the range sensor: a SwissRanger-like ToF, else a Kinect-like Z-depth camera
  CameraModel camera_model, depth_model;
  Pose T_head_camera = Pose::Identity(), T_head_depth = Pose::Identity();
  MocapBody head_body, goal_body;
  sim::CameraRays camera_rays, depth_rays;
  sim::TofOptions tof_options;
};
DemoRig make_demo_rig(const RobotModel& robot, bool tof, std::uint64_t seed);

// Colour classes as paper 000 made them: sample pixels of each coloured floor obstacle, here
// from a view straight down onto it with the robot's head camera.
Result<std::vector<ColourClass>> learn_classes(const sim::Scene& scene,
                                               const sim::CameraRays& rays);

// The maps' settings for the rig: its camera, and its range sensor with the filters the loop
// needs; for the ToF, paper 000's offset calibration done at set-up on a simulated wall.
Result<mapping::MapSettings> demo_map_settings(const DemoRig& rig, const GridSpec& grid,
                                               std::vector<ColourClass> classes);

// The loop as the demo runs it: the robot's step cycle, the replanning options, and the view of
// the maps (unseen floor open, what the robot cannot step onto an obstacle, the camera's flat
// obstacles grown by a margin that halves twice when it boxes the robot in).
loop::LoopSettings demo_loop_settings(const RobotModel& robot, std::uint32_t max_steps,
                                      double epsilon, std::size_t expansions);

// Where the demo's time per step goes [s, summed].
struct StageTimes {
  double render = 0, localize = 0, device = 0;
};

struct DemoSensing {
  std::uint64_t seed = 1;
  bool video = true;
  std::uint32_t keep_frames = 0;  // the maps of the first N frames to out/frames/
  std::string out;
};

// At every stance change: the simulator renders the head camera and the range sensor; mocap
// gives the head's and the goal's poses (marker fits) and the encoders the legs' angles; the maps
// are updated in one submit. Every fifth frame is scored against the truth.
class DemoPerception final : public loop::Perception {
 public:
  DemoPerception(const sim::Scene& scene, const sim::ScriptedWalk& walk, const RobotModel& robot,
                 const DemoRig& rig, mapping::MapBuilder& maps, DemoSensing sensing)
      : scene_(scene),
        walk_(walk),
        robot_(robot),
        rig_(rig),
        maps_(maps),
        sensing_(std::move(sensing)) {}
  Result<loop::Percept> perceive(const loop::Tick& tick) override;

  // The mosaic now, fetched when this frame's update did not bring it; null when that fails.
  const FloorMosaic* mosaic();
  // The last frame scored too, if it was not; then the scores.
  const std::vector<MapScore>& final_scores();
  const StageTimes& times() const { return times_; }
  double stance_error_mm_sum() const { return stance_error_mm_; }

 private:
  const sim::Scene& scene_;
  const sim::ScriptedWalk& walk_;
  const RobotModel& robot_;
  const DemoRig& rig_;
  mapping::MapBuilder& maps_;
  DemoSensing sensing_;
  bool mosaic_fresh_ = false;
  std::optional<LastView> last_view_;
  std::vector<MapScore> scores_;
  StageTimes times_;
  double stance_error_mm_ = 0;
};

// The goal stance at the goal's marker, set again when the marker moves by 5 cm or turns by
// 0.1 rad; the planner's replan follows a moved goal, keeping what still holds of the plan.
class MocapGoal final : public loop::GoalPolicy {
 public:
  explicit MocapGoal(const RobotModel& robot) : robot_(robot) {}
  Decision update(const loop::Tick& tick, const loop::Percept& percept, const OccupancyGrid& view,
                  planner::FootstepPlanner& planner) override;

 private:
  const RobotModel& robot_;
  std::optional<Pose> goal_seen_;  // the marker pose the planner's goal was made from
};

// The experimenter (a box put onto the robot's path at the fifth stance change, 0.8 m ahead;
// the crossing obstacles held short of the robot), the pictures, the maps of a first refusal, and
// the progress on a terminal.
class DemoObserver final : public loop::LoopObserver {
 public:
  struct Settings {
    std::uint32_t max_steps = 60;
    bool video = true, progress = true;
    std::string out;
  };
  DemoObserver(sim::Scene& scene, const sim::ScriptedWalk& walk, const RobotModel& robot,
               DemoPerception& perception, Settings settings)
      : scene_(scene),
        walk_(walk),
        robot_(robot),
        perception_(perception),
        settings_(std::move(settings)),
        film_(settings_.out, settings_.video),
        wall0_(std::chrono::steady_clock::now()) {}
  ~DemoObserver() override;
  void before_frame(const loop::Tick& tick) override;
  void decided(const loop::Tick& tick, const loop::Percept& percept,
               const planner::FootstepPlanner& planner, const std::vector<planner::Footstep>& plan,
               bool at_goal) override;
  std::uint32_t video_frames() const { return film_.video_frames(); }
  void no_plan(const loop::Tick& tick, const loop::Percept& percept, const std::string& reason,
               const OccupancyGrid& view_occupancy, const HeightMap& view_heights,
               bool first) override;
  void stepped(const loop::Tick& tick, const loop::Percept& percept, const loop::Landing& landing,
               const planner::PlanResult& plan) override;

 private:
  sim::Scene& scene_;
  const sim::ScriptedWalk& walk_;
  const RobotModel& robot_;
  DemoPerception& perception_;
  Settings settings_;
  FloorFilm film_;
  std::vector<std::array<double, 3>> taken_;
  std::chrono::steady_clock::time_point wall0_;
  bool progress_shown_ = false;
};

}  // namespace stepmap::apps
