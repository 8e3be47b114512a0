// The lattice: snapping, keys, footholds, and the steps between stances with their validity
// over the Terrain.
#include <algorithm>
#include <array>
#include <cmath>

#include "stepmap/planner/lattice_keys.h"
#include "stepmap/planner/lattice_search.h"
#include "stepmap/planner/planner_core.h"

namespace stepmap::planner {

using namespace lattice;

FootPose PlannerCore::to_lattice_frame(const FootPose& f) const {
  const double dx = f.x - lattice_frame_.x, dy = f.y - lattice_frame_.y;
  return {lattice_cos_ * dx + lattice_sin_ * dy, -lattice_sin_ * dx + lattice_cos_ * dy,
          wrap_angle(f.theta - lattice_frame_.theta)};
}

FootPose PlannerCore::snap(const FootPose& f) const {
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const FootPose l = to_lattice_frame(f);
  const double u = std::round(l.x / q) * q;
  const double v = (std::round(l.y / q - lattice_row_offset_) + lattice_row_offset_) * q;
  const long bins = options_.heading_bins;
  const long t = ((std::lround(l.theta / bin) % bins) + bins) % bins;
  return {lattice_frame_.x + lattice_cos_ * u - lattice_sin_ * v,
          lattice_frame_.y + lattice_sin_ * u + lattice_cos_ * v, bin_theta_[std::size_t(t)]};
}

FootPose PlannerCore::lattice_pose(std::uint64_t key) const {
  const double q = options_.lattice_xy;
  const double u = static_cast<double>(key_i(key)) * q;
  const double v = (static_cast<double>(key_j(key)) + lattice_row_offset_) * q;
  return {lattice_frame_.x + lattice_cos_ * u - lattice_sin_ * v,
          lattice_frame_.y + lattice_sin_ * u + lattice_cos_ * v,
          bin_theta_[std::size_t((key >> 48) & 0x7FFF)]};
}

bool PlannerCore::on_lattice(const FootPose& f) const {
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const FootPose l = to_lattice_frame(f);
  const double fi = l.x / q, fj = l.y / q - lattice_row_offset_, fb = l.theta / bin;
  return std::abs(fi - std::round(fi)) <= 1e-6 && std::abs(fj - std::round(fj)) <= 1e-6 &&
         std::abs(fb - std::round(fb)) <= 1e-6;
}

void PlannerCore::set_lattice_frame(const FootPose& frame) {
  lattice_frame_ = frame;
  lattice_cos_ = std::cos(frame.theta);  // snap() and h() run for every new state
  lattice_sin_ = std::sin(frame.theta);
  const std::uint32_t bins = options_.heading_bins;
  const double bin = 2 * M_PI / bins;
  bin_theta_.resize(bins);
  bin_cos_.resize(bins);
  bin_sin_.resize(bins);
  for (std::uint32_t b = 0; b < bins; ++b) {
    const double t = b <= bins / 2 ? double(b) : double(b) - bins;
    bin_theta_[b] = wrap_angle(frame.theta + t * bin);
    bin_cos_[b] = std::cos(bin_theta_[b]);
    bin_sin_[b] = std::sin(bin_theta_[b]);
  }
}

Stance PlannerCore::snap(const Stance& s) const {
  Stance out = s;
  out.left = snap(s.left);
  out.right = snap(s.right);
  return out;
}

std::uint64_t PlannerCore::lattice_key(const FootPose& f) const {
  // 24 bits each for the x and y lattice indices (offset to be non-negative), then the heading bin.
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const FootPose l = to_lattice_frame(f);
  const std::uint64_t ix =
      static_cast<std::uint64_t>(std::llround(l.x / q) + (1ll << 23)) & 0xFFFFFFull;
  const std::uint64_t iy =
      static_cast<std::uint64_t>(std::llround(l.y / q - lattice_row_offset_) + (1ll << 23)) &
      0xFFFFFFull;
  const long t = std::lround(l.theta / bin) % static_cast<long>(options_.heading_bins);
  const std::uint64_t it =
      static_cast<std::uint64_t>((t + options_.heading_bins) % options_.heading_bins);
  return ix | (iy << 24) | (it << 48);
}

Foothold PlannerCore::foothold(const FootPose& f) const {
  return foothold(f, lattice_key(f));
}

Foothold PlannerCore::foothold(const FootPose& f, std::uint64_t key) const {
  return footholds_.get(key, [&] { return terrain_.foothold(f, robot_); });
}

StepCosts PlannerCore::step_costs() const {
  return {options_.step_cost, options_.turn_cost, options_.side_cost, options_.goal_tolerance_xy,
          options_.goal_tolerance_theta};
}

bool PlannerCore::within_goal_tolerance(const Stance& s, Foot f) const {
  const FootPose& a = s.foot(f);
  const FootPose& b = goal_.foot(f);
  const double tol = options_.goal_tolerance_xy + 1e-9;  // every expansion asks: no hypot()
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) <= tol * tol &&
         std::abs(wrap_angle(a.theta - b.theta)) <= options_.goal_tolerance_theta + 1e-9;
}

bool PlannerCore::at_goal(const Stance& s) const {
  return within_goal_tolerance(s, Foot::Left) && within_goal_tolerance(s, Foot::Right);
}

std::string PlannerCore::stand(Stance& s) const {
  for (Foot f : {Foot::Left, Foot::Right}) {
    const Foothold fh = terrain_.foothold(s.foot(f), robot_);
    if (!fh.ok && !fh.uneven)  // the robot stands where it stands: see Foothold::uneven
      return std::string("the ") + to_string(f) + " foot cannot stand there: " + fh.reason;
    s.z(f) = fh.z;
  }
  return {};
}

Result<Stance> PlannerCore::lattice_stance(const Stance& in) const {
  Stance s = snap(in);
  for (Foot f : {Foot::Left, Foot::Right}) {
    const Foothold fh = terrain_.foothold(s.foot(f), robot_);
    if (!fh.ok)
      return make_error(std::string("the ") + to_string(f) +
                        " foot cannot stand there: " + fh.reason);
    s.z(f) = fh.z;
  }
  return s;
}

std::vector<std::pair<Stance, double>> PlannerCore::successors(const Stance& s) const {
  std::vector<std::pair<Stance, double>> out;
  const FootPose& support = s.foot(s.support);
  const std::uint64_t key = lattice_key(support);
  expand(
      s, on_lattice(support) ? &key : nullptr, [](std::uint64_t) { return false; },
      [&](const Stance& next, double cost, std::uint64_t) {
        out.push_back({next, cost});
      });
  return out;
}

bool PlannerCore::can_close(const Stance& s, Footstep* closing, int& count, double& cost) const {
  const Foot last = s.support;
  const FootPose& swing_goal = goal_.foot(other(last));
  count = 0;
  closing[0] = {other(last), swing_goal, goal_.z(other(last))};
  if (within_goal_tolerance(s, last)) {
    if (within_goal_tolerance(s, other(last))) {
      cost = 0;
      return true;
    }
    // One step: the other foot onto its goal pose. (A pair would begin with the same step and
    // only add one.)
    if (!step_valid(s, closing[0], &cost)) return false;
    count = 1;
    return true;
  }
  // Not with the heading field, which has no states for it; seeding it with them guided it worse
  // (docs/PERFORMANCE.md, "the pair's seeds at its least cost; no pair with the heading field").
  if (options_.heading_heuristic) return false;
  // A pair: the other foot exactly onto its goal pose, then the last-placed foot onto its own. The
  // first must be no longer, turn no more and move the virtual midpoint no more than the reach the
  // heuristic counts a step by (closing_reach_), so that h stays below the pair's cost.
  const FootPose& stand = s.foot(last);
  const double dx = swing_goal.x - stand.x, dy = swing_goal.y - stand.y;
  const StepReach& r = closing_reach_;
  if (dx * dx + dy * dy > r.one * r.one) return false;
  if (std::abs(wrap_angle(swing_goal.theta - stand.theta)) > r.turn) return false;
  double mx = 0, my = 0;
  virtual_midpoint(last, stand, robot_.stance_width, mx, my);
  const Vec2& goal_mid = goal_mid_[static_cast<int>(other(last))];
  if (std::hypot(mx - goal_mid.x, my - goal_mid.y) > r.mid) return false;
  double first = 0, second = 0;
  if (!step_valid(s, closing[0], &first)) return false;
  Stance between = s;
  take_step(between, closing[0]);
  closing[1] = {last, goal_.foot(last), goal_.z(last)};
  if (!step_valid(between, closing[1], &second)) return false;
  count = 2;
  cost = first + second;
  return true;
}

PlannerCore::SupportFrame PlannerCore::support_frame(const Stance& from) const {
  const Foot support = from.support;
  const FootPose& stand = from.foot(support);
  SupportFrame f;
  f.c = std::cos(stand.theta);
  f.s = std::sin(stand.theta);
  f.stand_sole = sole_of(stand, robot_);
  f.lift_sole = sole_of(from.foot(other(support)), robot_);
  return f;
}

FootPose PlannerCore::landing(const Stance& from, const SupportFrame& frame,
                              const StepDelta& step) const {
  return snap(apply_step(from.foot(from.support), from.support, step, frame.c, frame.s));
}

bool PlannerCore::transition(const Stance& from, const SupportFrame& frame, const FootPose& landed,
                             Stance& to, double& cost) const {
  const Foot swing = other(from.support);
  Footstep fs{swing, landed, 0};
  double z = 0;
  if (!step_valid(from, frame, fs, &cost, &z)) return false;
  to = from;
  to.support = swing;
  to.foot(swing) = landed;
  to.z(swing) = z;
  return true;
}

bool PlannerCore::step_valid(const Stance& from, const Footstep& to, double* cost) const {
  return step_valid(from, support_frame(from), to, cost);
}

bool PlannerCore::step_valid(const Stance& from, const SupportFrame& frame, const Footstep& to,
                             double* cost, double* landed_z) const {
  const Foot support = from.support;
  if (to.foot != other(support)) return false;
  const FootPose& stand = from.foot(support);
  const double c = frame.c, s = frame.s;
  // Within the kinematic envelope of the step library (a closing step is not a library step):
  // the landing pose in the support foot's frame, mirrored for right support, inside the
  // library's bounding box grown by the lattice rounding.
  {
    const double dx = c * (to.pose.x - stand.x) + s * (to.pose.y - stand.y);
    double dy = -s * (to.pose.x - stand.x) + c * (to.pose.y - stand.y);
    double dt = wrap_angle(to.pose.theta - stand.theta);
    if (support == Foot::Right) {
      dy = -dy;
      dt = -dt;
    }
    const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
    if (!envelope_.contains(dx, dy, dt, q, bin)) return false;
  }
  // The landing sole must not overlap the support sole.
  const std::array<Vec2, 4> land = sole_of(to.pose, robot_);
  if (polygons_overlap(land, frame.stand_sole)) return false;
  const Foothold fh = foothold(to.pose);
  if (!landing_clear(from, frame, to.pose, land, fh)) return false;
  if (cost) {
    // The step's turn and width are measured against the support foot, as the library is.
    const double lx = -s * (to.pose.x - stand.x) + c * (to.pose.y - stand.y);  // lateral offset
    const double width = std::abs(lx);
    *cost = options_.step_cost +
            options_.turn_cost * std::abs(wrap_angle(to.pose.theta - stand.theta)) +
            options_.side_cost * std::abs(width - robot_.stance_width);
  }
  if (landed_z) *landed_z = fh.z;
  return true;
}

bool PlannerCore::landing_clear(const Stance& from, const SupportFrame& frame,
                                const FootPose& landed, const std::array<Vec2, 4>& land,
                                const Foothold& fh) const {
  const Foot support = from.support;
  const FootPose& stand = from.foot(support);
  const double z_stand = from.z(support), z_lift = from.z(other(support));
  if (!fh.ok) return false;
  if (fh.z - z_stand > robot_.max_step_up + 1e-9 || z_stand - fh.z > robot_.max_step_down + 1e-9)
    return false;
  // The swing, from where the foot stands to where it lands, passes only over what is lower than
  // the clearance above the higher of the two.
  const double swing_top = std::max(z_lift, fh.z) + robot_.step_over_height;
  // Both soles, and so their hull, lie within the disk about the midway point of their centres
  // that reaches a sole's half diagonal past each: where the terrain's clearance layer shows open
  // floor over that disk, the exact test is not needed (most of the floor). Where this disk is
  // not clear the exact test mostly fails too, so smaller disks would not pay.
  const FootPose& lift = from.foot(other(support));
  const double sdx = landed.x - lift.x, sdy = landed.y - lift.y;
  if (!terrain_.clear_within(0.5 * (lift.x + landed.x), 0.5 * (lift.y + landed.y),
                             0.5 * std::sqrt(sdx * sdx + sdy * sdy) + sole_radius_,
                             swing_top + 1e-9)) {
    std::array<Vec2, 8> sweep;
    std::array<Vec2, 16> hull_scratch;
    std::copy(frame.lift_sole.begin(), frame.lift_sole.end(), sweep.begin());
    std::copy(land.begin(), land.end(), sweep.begin() + 4);
    if (terrain_.exceeds(convex_hull(std::span(sweep), std::span(hull_scratch)), swing_top + 1e-9))
      return false;
  }
  // The legs do not straddle anything the feet could not pass over.
  const double legs_top = std::max(z_stand, fh.z) + robot_.step_over_height + 1e-9;
  const double ldx = landed.x - stand.x, ldy = landed.y - stand.y;
  if (!terrain_.clear_within(0.5 * (stand.x + landed.x), 0.5 * (stand.y + landed.y),
                             0.5 * std::sqrt(ldx * ldx + ldy * ldy), legs_top)) {
    const Vec2 legs[2] = {{stand.x, stand.y}, {landed.x, landed.y}};
    if (terrain_.exceeds(legs, legs_top)) return false;
  }
  return true;
}

}  // namespace stepmap::planner
