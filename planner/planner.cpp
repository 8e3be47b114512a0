#include "stepmap/planner/planner.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

#include "stepmap/planner/lattice_keys.h"
#include "stepmap/planner/planner_core.h"

namespace stepmap::planner {

using namespace lattice;

Clock steady_clock_seconds() {
  return [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Found:
      return "found";
    case PlanStatus::Partial:
      return "partial";
    case PlanStatus::NoPlan:
      break;
  }
  return "no plan";
}

Result<PlannerCore> PlannerCore::create(RobotModel robot, Terrain terrain, PlannerOptions options,
                                        Clock clock) {
  STEPMAP_TRY(validate(robot));
  if (!(options.lattice_xy > 0) || options.heading_bins < 4 || !(options.epsilon >= 1.0) ||
      !(options.epsilon_step > 0) || !(options.goal_tolerance_xy > 0) || !(options.step_cost > 0) ||
      !(options.turn_cost >= 0) || !(options.side_cost >= 0)) {
    return make_error(
        "planner options: lattice > 0, >= 4 heading bins, epsilon >= 1, positive tolerances and "
        "step cost, non-negative turn and side costs");
  }
  if (!(options.field_cell >= 0) || !std::isfinite(options.field_cell))
    return make_error(
        "planner options: the distance field's cell must be a size >= 0 [m] (0: the lattice's)");
  if (options.heading_heuristic && !(options.heading_cell > 0 && options.heading_max_states > 0))
    return make_error(
        "planner options: the heading field needs a block size > 0 and a state budget");
  if (options.free_space_heuristic && options.step_cost < 0.01)
    return make_error(
        "planner options: the free-space table needs a step cost of at least 0.01 (it counts in "
        "steps of 1/512)");
  PlannerCore p;
  p.robot_ = std::move(robot);
  p.terrain_ = std::move(terrain);
  p.options_ = options;
  p.clock_ = std::move(clock);
  // Reach of one step and of two (the same foot again, after a mirrored step: lateral offsets
  // cancel), each grown by what snapping to the lattice can add: half a cell diagonal per landing,
  // and half a heading bin's rotation of the second step.
  const double q = p.options_.lattice_xy, half_bin = M_PI / p.options_.heading_bins;
  p.reach_ = max_step_reach(p.robot_) + q * M_SQRT1_2;
  double two = 0;
  for (const StepDelta& a : p.robot_.steps) {
    for (const StepDelta& b : p.robot_.steps) {
      const double c = std::cos(a.dtheta), s = std::sin(a.dtheta);
      const double bx = b.dx, by = -b.dy;  // b mirrored: taken from the other support foot
      two = std::max(two, std::hypot(a.dx + c * bx - s * by, a.dy + s * bx + c * by));
    }
  }
  p.reach2_ = two + 2 * q * M_SQRT1_2 + max_step_reach(p.robot_) * std::sin(half_bin);
  // The virtual midpoint's reach (planner/free_space_cost.h): each library step's move of it,
  // plus the landing's rounding (half a cell diagonal, and half a bin's swing of the offset).
  for (const StepDelta& d : p.robot_.steps) {
    double sx = 0, sy = 0, lx = 0, ly = 0;
    virtual_midpoint(Foot::Left, {0, 0, 0}, p.robot_.stance_width, sx, sy);
    virtual_midpoint(Foot::Right, {d.dx, d.dy, d.dtheta}, p.robot_.stance_width, lx, ly);
    p.mid_reach_ = std::max(p.mid_reach_, std::hypot(lx - sx, ly - sy));
  }
  p.mid_reach_ += q * M_SQRT1_2 + 0.5 * p.robot_.stance_width * half_bin;
  for (const StepDelta& s : p.robot_.steps) p.max_turn_ = std::max(p.max_turn_, std::abs(s.dtheta));
  p.envelope_ = step_library_box(p.robot_);
  // Snapping to the heading lattice can add up to half a bin to a step's turn.
  p.max_turn_ += M_PI / p.options_.heading_bins;
  p.set_lattice_frame({});
  p.closing_reach_ = p.step_reach();
  p.sole_radius_ = 0.5 * std::hypot(p.robot_.foot_length, p.robot_.foot_width);
  p.mid_tolerance_ = mid_goal_tolerance(p.step_costs(), p.robot_.stance_width);
  // Every swing and legs test has a limit of at least the lowest floor plus the step-over height.
  p.terrain_.set_clearance_threshold(p.robot_.step_over_height);
  // The library's steps on the lattice, from each heading bin of either support foot, in the
  // lattice frame (a step's relation to its support does not depend on the frame).
  {
    const std::uint32_t bins = p.options_.heading_bins;
    const double bin = 2 * M_PI / bins;
    p.lattice_steps_.clear();
    for (const Foot support : {Foot::Left, Foot::Right}) {
      for (std::uint32_t b = 0; b < bins; ++b) {
        const double theta = wrap_angle((b <= bins / 2 ? double(b) : double(b) - bins) * bin);
        const double c = std::cos(theta), s = std::sin(theta);
        const FootPose stand{0, 0, theta};
        const auto stand_sole = sole_of(stand, p.robot_);
        for (const StepDelta& step : p.robot_.steps) {
          const FootPose exact = apply_step(stand, support, step, c, s);
          LatticeStep ls;
          ls.di = static_cast<std::int32_t>(std::llround(exact.x / q));
          ls.dj = static_cast<std::int32_t>(std::llround(exact.y / q));
          const long t = std::lround(exact.theta / bin);
          ls.bin = static_cast<std::uint32_t>(((t % long(bins)) + long(bins)) % long(bins));
          const std::uint32_t lb = ls.bin;
          const double land_theta =
              wrap_angle((lb <= bins / 2 ? double(lb) : double(lb) - bins) * bin);
          const FootPose land{ls.di * q, ls.dj * q, land_theta};
          // step_valid's envelope and overlap tests, and its cost, on these two poses.
          const double dx = c * land.x + s * land.y;
          double dy = -s * land.x + c * land.y;
          double dt = wrap_angle(land.theta - theta);
          const double lateral = dy;
          if (support == Foot::Right) {
            dy = -dy;
            dt = -dt;
          }
          ls.ok = p.envelope_.contains(dx, dy, dt, q, bin) &&
                  !polygons_overlap(sole_of(land, p.robot_), stand_sole);
          ls.cost = p.options_.step_cost +
                    p.options_.turn_cost * std::abs(wrap_angle(land.theta - theta)) +
                    p.options_.side_cost * std::abs(std::abs(lateral) - p.robot_.stance_width);
          p.lattice_steps_.push_back(ls);
        }
      }
    }
  }
  if (p.options_.free_space_heuristic) {
    // Over the map's extent from any goal on it: its diagonal.
    const GridSpec& g = p.terrain_.primary_grid();
    const double diagonal = std::hypot(g.width * g.resolution, g.height * g.resolution);
    p.lattice_reach_ = FreeSpaceCost::lattice_reach(p.robot_, q, p.options_.heading_bins);
    p.closing_reach_ = {std::min(p.reach_, p.lattice_reach_.one),
                        std::min(p.max_turn_, p.lattice_reach_.turn),
                        std::min(p.mid_reach_, p.lattice_reach_.mid)};
    p.free_space_ = FreeSpaceCost::shared(p.robot_, p.step_costs(), q, p.options_.heading_bins,
                                          diagonal + p.reach_, p.options_.free_space_max_cells);
  }
  return p;
}

Status PlannerCore::set_goal(const Stance& goal_in) {
  // The free-space table holds for the robot's nominal stance: both soles along one heading, the
  // stance width apart (what stance_at makes).
  const double c = std::cos(goal_in.left.theta), sn = std::sin(goal_in.left.theta);
  const double ax = goal_in.left.x - goal_in.right.x, ay = goal_in.left.y - goal_in.right.y;
  const double along = c * ax + sn * ay, across = -sn * ax + c * ay;
  const bool nominal = std::abs(wrap_angle(goal_in.left.theta - goal_in.right.theta)) <=
                           2 * M_PI / options_.heading_bins &&
                       std::abs(along) <= 1.5 * options_.lattice_xy &&
                       std::abs(across - robot_.stance_width) <= 1.5 * options_.lattice_xy;
  // With the table, the lattice is the goal's frame, and a nominal goal's soles are put exactly
  // where the table has them.
  FootPose frame{};
  if (free_space_) {
    frame = {0.5 * (goal_in.left.x + goal_in.right.x), 0.5 * (goal_in.left.y + goal_in.right.y),
             goal_in.left.theta};
  }
  const FootPose old_frame = lattice_frame_;
  set_lattice_frame(frame);
  if (free_space_)
    lattice_row_offset_ = 0.5 * FreeSpaceCost::row_shift(robot_.stance_width, options_.lattice_xy);
  Stance goal = snap(goal_in);
  if (free_space_ && nominal) {
    const double v = FreeSpaceCost::goal_sole_y(robot_.stance_width, options_.lattice_xy);
    goal.left = {frame.x - lattice_sin_ * v, frame.y + lattice_cos_ * v, frame.theta};
    goal.right = {frame.x + lattice_sin_ * v, frame.y - lattice_cos_ * v, frame.theta};
  }
  auto restore = [&] {
    set_lattice_frame(old_frame);
  };
  for (Foot f : {Foot::Left, Foot::Right}) {
    const Foothold fh = terrain_.foothold(goal.foot(f), robot_);
    if (!fh.ok) {
      restore();
      return make_error(std::string("goal: the ") + to_string(f) +
                        " foot cannot stand there: " + fh.reason);
    }
  }
  // Foothold results are cached by lattice key, which means another pose in another frame.
  if (frame.x != old_frame.x || frame.y != old_frame.y || frame.theta != old_frame.theta)
    footholds_.forget();
  const double t0 = clock_();
  const std::vector<Vec2> points = {{goal.left.x, goal.left.y}, {goal.right.x, goal.right.y}};
  if (!has_goal_) {
    // By default the lattice's spacing; with the heading field the map's own cells, since its wall
    // test reads the field's value range per block and coarse cells widen those into weaker
    // bounds (docs/PERFORMANCE.md, "the heading field").
    const double cell = options_.field_cell > 0      ? options_.field_cell
                        : options_.heading_heuristic ? terrain_.primary_grid().resolution
                                                     : options_.lattice_xy;
    field_.build(terrain_, robot_, points,
                 static_cast<std::uint32_t>(
                     std::max(1l, std::lround(cell / terrain_.primary_grid().resolution))));
  } else {
    field_.move_goal(points);
  }
  upkeep_s_ = clock_() - t0;
  heading_stale_ = true;  // seeded at the next plan, for this goal and lattice frame
  goal_ = goal;
  free_space_goal_ = free_space_ && nominal;
  virtual_midpoint(Foot::Left, goal_.left, robot_.stance_width, goal_mid_[0].x, goal_mid_[0].y);
  virtual_midpoint(Foot::Right, goal_.right, robot_.stance_width, goal_mid_[1].x, goal_mid_[1].y);
  goal_.left_z = terrain_.foothold(goal.left, robot_).z;
  goal_.right_z = terrain_.foothold(goal.right, robot_).z;
  has_goal_ = true;
  return ok_status();
}

void PlannerCore::terrain_changed(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                                  std::uint32_t j1) {
  terrain_.refresh(i0, j0, i1, j1);
  footholds_.forget();  // cheap to refill; exactness over cleverness
  heading_stale_ = true;
  if (!has_goal_) return;
  const double t0 = clock_();
  field_.update_cells(terrain_, i0, j0, i1, j1);
  upkeep_s_ = clock_() - t0;
}

Status PlannerCore::update_maps(const OccupancyGrid* occupancy, const HeightMap* heights,
                                std::optional<CellBox> within) {
  OccupancyGrid* occ = terrain_.mutable_occupancy();
  HeightMap* hm = terrain_.mutable_heights();
  if ((occupancy != nullptr) != (occ != nullptr) || (heights != nullptr) != (hm != nullptr))
    return make_error("planner: update_maps needs the same kinds of map the planner was made with");
  if ((occupancy && !(occupancy->grid == occ->grid)) || (heights && !(heights->grid == hm->grid)))
    return make_error("planner: update_maps needs maps on the planner's grids");
  const GridSpec& g = terrain_.primary_grid();
  const CellBox box = within ? *within : CellBox::all(g);
  if (box.empty()) return ok_status();
  if (box.i1 >= g.width || box.j1 >= g.height)
    return make_error("planner: update_maps was given a box past the grid");
  std::uint32_t i0 = g.width, j0 = g.height, i1 = 0, j1 = 0;
  for (std::uint32_t j = box.j0; j <= box.j1; ++j) {
    for (std::uint32_t i = box.i0; i <= box.i1; ++i) {
      const std::size_t c = g.index(i, j);
      bool changed = false;
      if (occupancy && occ->cells[c] != occupancy->cells[c]) {
        occ->cells[c] = occupancy->cells[c];
        changed = true;
      }
      // Bitwise, so that an unknown (NaN) cell staying unknown is no change.
      if (heights && std::bit_cast<std::uint32_t>(hm->height[c]) !=
                         std::bit_cast<std::uint32_t>(heights->height[c])) {
        hm->height[c] = heights->height[c];
        changed = true;
      }
      if (!changed) continue;
      i0 = std::min(i0, i);
      j0 = std::min(j0, j);
      i1 = std::max(i1, i);
      j1 = std::max(j1, j);
    }
  }
  if (i0 <= i1) terrain_changed(i0, j0, i1, j1);
  return ok_status();
}

// The facade: every call goes to the machinery behind it.

FootstepPlanner::FootstepPlanner(std::unique_ptr<PlannerCore> core) : core_(std::move(core)) {}
FootstepPlanner::FootstepPlanner(FootstepPlanner&&) noexcept = default;
FootstepPlanner& FootstepPlanner::operator=(FootstepPlanner&&) noexcept = default;
FootstepPlanner::~FootstepPlanner() = default;

Result<FootstepPlanner> FootstepPlanner::create(RobotModel robot, Terrain terrain,
                                                PlannerOptions options, Clock clock) {
  auto core = PlannerCore::create(std::move(robot), std::move(terrain), options, std::move(clock));
  if (!core) return core.error();
  return FootstepPlanner(std::make_unique<PlannerCore>(std::move(*core)));
}

Status FootstepPlanner::set_goal(const Stance& goal) {
  return core_->set_goal(goal);
}
const Stance& FootstepPlanner::goal() const {
  return core_->goal();
}
PlanResult FootstepPlanner::plan(const Stance& start) {
  return core_->plan(start);
}
PlanResult FootstepPlanner::replan(const Stance& current, const PlanResult& previous) {
  return core_->replan(current, previous);
}
const Terrain& FootstepPlanner::terrain() const {
  return core_->terrain();
}
Terrain& FootstepPlanner::mutable_terrain() {
  return core_->mutable_terrain();
}
void FootstepPlanner::terrain_changed(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                                      std::uint32_t j1) {
  core_->terrain_changed(i0, j0, i1, j1);
}
Status FootstepPlanner::update_maps(const OccupancyGrid* occupancy, const HeightMap* heights,
                                    std::optional<CellBox> within) {
  return core_->update_maps(occupancy, heights, within);
}
bool FootstepPlanner::step_valid(const Stance& from, const Footstep& to, double* cost) const {
  return core_->step_valid(from, to, cost);
}
bool FootstepPlanner::at_goal(const Stance& s) const {
  return core_->at_goal(s);
}
Result<Footstep> FootstepPlanner::joystick_step(const Stance& current, double forward, double left,
                                                double turn) const {
  return core_->joystick_step(current, forward, left, turn);
}
const RobotModel& FootstepPlanner::robot() const {
  return core_->robot();
}
const PlannerOptions& FootstepPlanner::options() const {
  return core_->options();
}
PlannerOptions& FootstepPlanner::mutable_options() {
  return core_->mutable_options();
}
const DistanceField& FootstepPlanner::heuristic() const {
  return core_->heuristic();
}
double FootstepPlanner::heuristic_upkeep_s() const {
  return core_->heuristic_upkeep_s();
}
Result<Stance> FootstepPlanner::lattice_stance(const Stance& s) const {
  return core_->lattice_stance(s);
}
std::vector<std::pair<Stance, double>> FootstepPlanner::successors(const Stance& s) const {
  return core_->successors(s);
}
bool FootstepPlanner::goal_test(const Stance& s, Footstep* closing, int& count,
                                double& cost) const {
  return core_->goal_test(s, closing, count, cost);
}
double FootstepPlanner::heuristic_at(const Stance& s) {
  return core_->heuristic_at(s);
}
double FootstepPlanner::heading_lower_bound(const Stance& s) {
  return core_->heading_lower_bound(s);
}

}  // namespace stepmap::planner
