// The joystick: the safe step closest to a commanded motion.
#include "stepmap/planner/planner_core.h"

#include <algorithm>
#include <cmath>

#include "stepmap/planner/lattice_keys.h"

namespace stepmap::planner {

using namespace lattice;

Result<Footstep> PlannerCore::joystick_step(const Stance& current_in, double forward, double left,
                                            double turn) const {
  Stance current = snap(current_in);
  for (Foot f : {Foot::Left, Foot::Right}) {
    const Foothold fh = terrain_.foothold(current.foot(f), robot_);
    if (!fh.ok)
      return make_error(std::string("current stance: the ") + to_string(f) + " foot: " + fh.reason);
    current.z(f) = fh.z;
  }
  const FootPose& a = current.left;
  const FootPose& b = current.right;
  const double mx = (a.x + b.x) / 2, my = (a.y + b.y) / 2;
  const double heading =
      std::atan2(std::sin(a.theta) + std::sin(b.theta), std::cos(a.theta) + std::cos(b.theta));
  const double c = std::cos(heading), s = std::sin(heading);
  // A corridor as wide as the stance, from the midpoint along a direction in the robot frame.
  auto corridor_blocked = [&](double ox, double oy, double dir_x, double dir_y, double length) {
    const double n = std::hypot(dir_x, dir_y);
    if (n < 1e-9) return false;
    const double ux = (c * dir_x - s * dir_y) / n, uy = (s * dir_x + c * dir_y) / n;
    const double half = (robot_.stance_width + robot_.foot_width) / 2;
    const std::vector<Vec2> box = {{ox - uy * half, oy + ux * half},
                                   {ox + ux * length - uy * half, oy + uy * length + ux * half},
                                   {ox + ux * length + uy * half, oy + uy * length - ux * half},
                                   {ox + uy * half, oy - ux * half}};
    return terrain_.exceeds(convex_hull(box),
                            std::max(current.left_z, current.right_z) + robot_.step_over_height);
  };
  constexpr double kLookahead = 0.6;
  double want_fx = forward, want_fy = left;
  if ((forward != 0 || left != 0) && corridor_blocked(mx, my, forward, left, kLookahead)) {
    // Blocked ahead: side-step toward the nearer side whose corridor along the command is clear.
    want_fx = 0;
    want_fy = 0;
    for (double shift = 0.1; shift <= 1.0 + 1e-9 && want_fy == 0; shift += 0.1) {
      if (!corridor_blocked(mx - s * shift, my + c * shift, forward, left, kLookahead)) {
        want_fy = 1.0;
      } else if (!corridor_blocked(mx + s * shift, my - c * shift, forward, left, kLookahead)) {
        want_fy = -1.0;
      }
    }
  }
  const Foot support = current.support;
  double best_score = kInf;
  Footstep best{};
  const SupportFrame frame = support_frame(current);
  for (const StepDelta& step : robot_.steps) {
    Stance next;
    double cost = 0;
    if (!transition(current, frame, landing(current, frame, step), next, cost)) continue;
    const double nx = (next.left.x + next.right.x) / 2 - mx,
                 ny = (next.left.y + next.right.y) / 2 - my;
    const double fx = c * nx + s * ny, fy = -s * nx + c * ny;
    const double dtheta =
        wrap_angle(next.foot(other(support)).theta - current.foot(other(support)).theta) / 2;
    // Direction matters, not speed: compare with the command scaled to this step's length.
    const double want_n = std::hypot(want_fx, want_fy), got_n = std::hypot(fx, fy);
    const double tx = want_n > 0 ? want_fx / want_n * got_n : 0,
                 ty = want_n > 0 ? want_fy / want_n * got_n : 0;
    double score = std::hypot(fx - tx, fy - ty) + 0.1 * std::abs(dtheta - turn);
    if (want_n > 0) score -= 0.5 * (fx * want_fx + fy * want_fy) / want_n;  // prefer progress
    if (score < best_score) {
      best_score = score;
      best = {next.support, next.foot(next.support), next.z(next.support)};
    }
  }
  if (!std::isfinite(best_score)) return make_error("joystick: no safe step from this stance");
  return best;
}

}  // namespace stepmap::planner
