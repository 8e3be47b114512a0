#include "stepmap/sim/overhead_trials.h"

#include <cmath>
#include <numbers>

#include "stepmap/core/robot_body.h"
#include "stepmap/sim/tracer.h"
#include "stepmap/sim/walk.h"

namespace stepmap::sim {

Result<OverheadTrial> overhead_trial(const Scene& scene, const RobotModel& robot,
                                     const CameraRays& rays, const Pose& T_world_cam,
                                     std::uint64_t seed, bool left_support,
                                     const OverheadTrialOptions& o) {
  auto uniform = [seed](std::uint64_t k) {
    return hashed_uniform(seed, 900, k);
  };
  Scene s = scene;
  s.robot_start_x = (2 * uniform(0) - 1) * o.start_half_x;
  s.robot_start_y = (2 * uniform(1) - 1) * o.start_half_y;
  s.robot_start_yaw = (2 * uniform(2) - 1) * std::numbers::pi;
  // A short straight walk along the start heading: eight steps.
  const WalkParameters parameters = walk_parameters_for(robot);
  const double length = 8 * parameters.step_length;
  s.robot_waypoints = {Eigen::Vector2d(s.robot_start_x + length * std::cos(s.robot_start_yaw),
                                       s.robot_start_y + length * std::sin(s.robot_start_yaw))};
  auto walk = ScriptedWalk::plan(s, robot, parameters);
  if (!walk) return walk.error();
  // One of the walking steps of the wanted foot (not the first ones, nor the closing step).
  std::vector<const Footstep*> landings;
  const auto& steps = walk->steps();
  for (std::size_t k = 3; k + 2 < steps.size(); ++k) {
    if (steps[k].left == left_support) landings.push_back(&steps[k]);
  }
  if (landings.empty()) return make_error("overhead trial: the walk has no such landing");
  const Footstep& landing =
      *landings[static_cast<std::size_t>(uniform(3) * static_cast<double>(landings.size())) %
                landings.size()];
  OverheadTrial trial;
  trial.seed = seed;
  trial.left_support = left_support;
  trial.t = landing.t + 1e-4 + uniform(4) * o.max_delay_s;
  if (walk->left_support_at(trial.t) != left_support)
    return make_error("overhead trial: the support foot at the frame is not the landed one");
  auto legs = leg_readings(*walk, trial.t, seed, left_support);
  if (!legs) return legs.error();
  trial.encoders = legs->encoders;
  const std::array<LegAngles, 2>& truth = legs->truth;
  trial.T_world_head = walk->head_at(trial.t);
  trial.left_foot = walk->foot_at(trial.t, true);
  trial.right_foot = walk->foot_at(trial.t, false);
  const auto body = robot_body_boxes(robot, walk->pelvis_at(trial.t), truth[0], truth[1]);
  auto traced = TracedScene::build(s, trial.t, body);
  if (!traced) return traced.error();
  ColourOptions colour;
  colour.noise_sigma = o.noise_sigma;
  colour.seed = seed;
  colour.frame = 0;
  trial.image = render_colour(*traced, rays, T_world_cam, colour);
  return trial;
}

}  // namespace stepmap::sim
