#include "stepmap/sim/walk.h"

#include "stepmap/sim/sensors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stepmap::sim {

Pose head_sensor_pose(const Eigen::Vector3d& offset, double pitch) {
  const Eigen::Vector3d z(std::cos(pitch), 0, -std::sin(pitch));
  const Eigen::Vector3d x(0, -1, 0);
  Pose p = Pose::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = z.cross(x);
  p.linear().col(2) = z;
  p.translation() = offset;
  return p;
}

std::array<double, 12> hidden_compliance(std::uint64_t seed, bool left_support) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  // Support leg, for left support: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
  constexpr std::array<double, 6> kSupport{0.15, 0.8, -0.3, 0.5, -0.3, 0.5};
  std::array<double, 12> q{};
  const std::size_t support = left_support ? 0 : 6;
  for (std::size_t j = 0; j < 6; ++j) {
    // Mirroring swaps the sign of the yaw and roll joints.
    const bool mirrored = !left_support && (j == 0 || j == 1 || j == 5);
    q[support + j] = (mirrored ? -kSupport[j] : kSupport[j]) * kDeg;
  }
  for (std::size_t j = 0; j < 12; ++j) q[j] += (2 * hashed_uniform(seed, 500, j) - 1) * 0.08 * kDeg;
  return q;
}

WalkParameters walk_parameters_for(const RobotModel& robot) {
  WalkParameters p;
  if (robot.name == "nao") {
    p.step_length = 0.05;
    p.sway = 0.012;
    p.bob = 0.004;
  }
  return p;
}

Result<ScriptedWalk> ScriptedWalk::plan(const Scene& scene, const RobotModel& robot,
                                        const WalkParameters& parameters) {
  ScriptedWalk walk;
  walk.cycle_ = robot.step_cycle_s;
  walk.stance_width_ = robot.stance_width;
  walk.parameters_ = parameters;
  walk.chain_ = robot.chain;
  if (!(parameters.step_length > 0)) return make_error("walk: step length must be positive");
  // Midpoint samples every half step along the polyline start -> waypoints.
  std::vector<Eigen::Vector2d> points{{scene.robot_start_x, scene.robot_start_y}};
  for (const auto& w : scene.robot_waypoints) points.push_back(w);
  struct Mid {
    double x, y, yaw;
  };
  std::vector<Mid> mids{{scene.robot_start_x, scene.robot_start_y, scene.robot_start_yaw}};
  for (std::size_t k = 1; k < points.size(); ++k) {
    const Eigen::Vector2d d = points[k] - points[k - 1];
    const double length = d.norm();
    if (length < 1e-9) continue;
    const double yaw = std::atan2(d.y(), d.x());
    const int n = std::max(1, static_cast<int>(std::ceil(length / parameters.step_length)));
    for (int s = 1; s <= n; ++s) {
      const Eigen::Vector2d p = points[k - 1] + d * (static_cast<double>(s) / n);
      mids.push_back({p.x(), p.y(), yaw});
    }
  }
  // Initial stance, then one step per midpoint (alternating, right foot first), then a closing
  // step that brings the feet together at the last midpoint.
  auto foot = [&](const Mid& m, bool left, double t) {
    const double side = (left ? 0.5 : -0.5) * robot.stance_width;
    return Footstep{t, left, m.x - side * std::sin(m.yaw), m.y + side * std::cos(m.yaw), m.yaw};
  };
  walk.steps_.push_back(foot(mids[0], true, 0.0));
  walk.steps_.push_back(foot(mids[0], false, 0.0));
  bool left = false;
  double t = 0;
  for (std::size_t k = 1; k < mids.size(); ++k) {
    t += walk.cycle_;
    walk.steps_.push_back(foot(mids[k], left, t));
    left = !left;
  }
  t += walk.cycle_;
  walk.steps_.push_back(foot(mids.back(), left, t));
  return walk;
}

ScriptedWalk ScriptedWalk::standing(const RobotModel& robot, const WalkParameters& parameters,
                                    double x, double y, double yaw) {
  ScriptedWalk walk;
  walk.cycle_ = robot.step_cycle_s;
  walk.stance_width_ = robot.stance_width;
  walk.parameters_ = parameters;
  walk.chain_ = robot.chain;
  for (const bool left : {true, false}) {
    const double side = (left ? 0.5 : -0.5) * robot.stance_width;
    walk.steps_.push_back({0.0, left, x - side * std::sin(yaw), y + side * std::cos(yaw), yaw});
  }
  return walk;
}

Result<LegReadings> leg_readings(const ScriptedWalk& walk, double t, std::uint64_t seed,
                                 bool left_support) {
  LegReadings r;
  const auto compliance = hidden_compliance(seed, left_support);
  for (std::size_t leg = 0; leg < 2; ++leg) {
    auto q = walk.leg_angles_at(t, leg == 0);
    if (!q) return q.error();
    r.truth[leg] = *q;
    for (std::size_t j = 0; j < 6; ++j) r.encoders[leg][j] = (*q)[j] - compliance[6 * leg + j];
  }
  return r;
}

void ScriptedWalk::add_step(bool left, double x, double y, double yaw, double at) {
  const double t = std::max(last_landing(), at) + cycle_;
  steps_.push_back({t, left, x, y, yaw});
}

namespace {

Pose sole_pose(double x, double y, double yaw, double z) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

}  // namespace

Pose ScriptedWalk::foot_at(double t, bool left) const {
  // The foot's last landing at or before t, and its next landing.
  const Footstep* last = nullptr;
  const Footstep* next = nullptr;
  for (const Footstep& s : steps_) {
    if (s.left != left) continue;
    if (s.t <= t) {
      last = &s;
    } else {
      next = &s;
      break;
    }
  }
  if (!last) last = next;
  // A foot swings during the cycle that ends at its next landing.
  if (next && t > next->t - cycle_) {
    const double s = std::clamp((t - (next->t - cycle_)) / cycle_, 0.0, 1.0);
    const double yaw = last->yaw + s * std::remainder(next->yaw - last->yaw, 2 * std::numbers::pi);
    return sole_pose(last->x + s * (next->x - last->x), last->y + s * (next->y - last->y), yaw,
                     0.04 * std::sin(std::numbers::pi * s));
  }
  return sole_pose(last->x, last->y, last->yaw, 0.0);
}

bool ScriptedWalk::left_support_at(double t) const {
  // Supporting is the foot that is not swinging; at rest (both down) the left foot by convention.
  for (const Footstep& s : steps_) {
    if (s.t > t && t > s.t - cycle_ && s.t > 0) return !s.left;
  }
  return true;
}

Pose ScriptedWalk::pelvis_at(double t) const {
  const Pose l = foot_at(t, true), r = foot_at(t, false);
  const Eigen::Vector3d mid = 0.5 * (l.translation() + r.translation());
  const double yaw_l = std::atan2(l.linear()(1, 0), l.linear()(0, 0));
  const double yaw_r = std::atan2(r.linear()(1, 0), r.linear()(0, 0));
  const double yaw = yaw_l + 0.5 * std::remainder(yaw_r - yaw_l, 2 * std::numbers::pi);
  // Sway towards the support foot (one full period per two steps) and bob twice per period.
  const double phase = std::numbers::pi * t / cycle_;
  const bool walking = t > 0 && t < duration() - cycle_;
  const double sway = walking ? parameters_.sway * std::sin(phase) : 0.0;
  const double bob = walking ? parameters_.bob * std::sin(2 * phase) : 0.0;
  Pose pelvis = Pose::Identity();
  pelvis.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pelvis.translation() = Eigen::Vector3d(
      mid.x() - sway * std::sin(yaw), mid.y() + sway * std::cos(yaw), chain_.pelvis_height + bob);
  return pelvis;
}

Pose ScriptedWalk::head_at(double t) const {
  return pelvis_at(t) * pelvis_to_head(chain_);
}

Result<LegAngles> ScriptedWalk::leg_angles_at(double t, bool left) const {
  return leg_inverse(chain_, left, pelvis_at(t).inverse() * foot_at(t, left));
}

}  // namespace stepmap::sim
