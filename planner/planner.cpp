#include "planner/planner.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <queue>
#include <tuple>

namespace stepmap::planner {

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

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A lattice key's cell indices (lattice_key(): 24 bits each, offset to be non-negative).
long key_i(std::uint64_t key) {
  return static_cast<long>(key & 0xFFFFFFull) - (1l << 23);
}
long key_j(std::uint64_t key) {
  return static_cast<long>((key >> 24) & 0xFFFFFFull) - (1l << 23);
}

long floor_div(long a, long m) {
  return a >= 0 ? a / m : -((-a + m - 1) / m);
}

std::array<Vec2, 4> sole_of(const FootPose& f, const RobotModel& r) {
  return foot_corners(f, r.foot_length, r.foot_width);
}

struct StanceKeyHash {
  // The splitmix64 finaliser over both words: the open-addressing tables below index by the low
  // bits, and a plain multiply leaves those depending on the low bits of x alone (every state in
  // a lattice column shared a probe chain, which cost a third of the search time).
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t operator()(const StanceKey& k) const {
    return mix(k.a ^ mix(k.b + 0x9E3779B97F4A7C15ull));
  }
};

}  // namespace

Result<FootstepPlanner> FootstepPlanner::create(RobotModel robot, Terrain terrain,
                                                PlannerOptions options, Clock clock) {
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
  FootstepPlanner p;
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

FootPose FootstepPlanner::to_lattice_frame(const FootPose& f) const {
  const double dx = f.x - lattice_frame_.x, dy = f.y - lattice_frame_.y;
  return {lattice_cos_ * dx + lattice_sin_ * dy, -lattice_sin_ * dx + lattice_cos_ * dy,
          wrap_angle(f.theta - lattice_frame_.theta)};
}

FootPose FootstepPlanner::snap(const FootPose& f) const {
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const FootPose l = to_lattice_frame(f);
  const double u = std::round(l.x / q) * q;
  const double v = (std::round(l.y / q - lattice_row_offset_) + lattice_row_offset_) * q;
  const long bins = options_.heading_bins;
  const long t = ((std::lround(l.theta / bin) % bins) + bins) % bins;
  return {lattice_frame_.x + lattice_cos_ * u - lattice_sin_ * v,
          lattice_frame_.y + lattice_sin_ * u + lattice_cos_ * v, bin_theta_[std::size_t(t)]};
}

FootPose FootstepPlanner::lattice_pose(std::uint64_t key) const {
  const double q = options_.lattice_xy;
  const double u = static_cast<double>(key_i(key)) * q;
  const double v = (static_cast<double>(key_j(key)) + lattice_row_offset_) * q;
  return {lattice_frame_.x + lattice_cos_ * u - lattice_sin_ * v,
          lattice_frame_.y + lattice_sin_ * u + lattice_cos_ * v,
          bin_theta_[std::size_t((key >> 48) & 0x7FFF)]};
}

bool FootstepPlanner::on_lattice(const FootPose& f) const {
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const FootPose l = to_lattice_frame(f);
  const double fi = l.x / q, fj = l.y / q - lattice_row_offset_, fb = l.theta / bin;
  return std::abs(fi - std::round(fi)) <= 1e-6 && std::abs(fj - std::round(fj)) <= 1e-6 &&
         std::abs(fb - std::round(fb)) <= 1e-6;
}

void FootstepPlanner::set_lattice_frame(const FootPose& frame) {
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

Stance FootstepPlanner::snap(const Stance& s) const {
  Stance out = s;
  out.left = snap(s.left);
  out.right = snap(s.right);
  return out;
}

std::uint64_t FootstepPlanner::lattice_key(const FootPose& f) const {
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

void FootstepPlanner::forget_footholds() const {
  foothold_count_ = 0;
  if (++foothold_generation_ == 0) {  // wrapped: every stale entry must read as unused again
    std::fill(foothold_slots_.begin(), foothold_slots_.end(), FootholdSlot{});
    foothold_generation_ = 1;
  }
}

void FootstepPlanner::grow_footholds() const {
  std::vector<FootholdSlot> old(std::max<std::size_t>(1u << 12, 2 * foothold_slots_.size()));
  old.swap(foothold_slots_);
  const std::size_t mask = foothold_slots_.size() - 1;
  for (const FootholdSlot& e : old) {
    if (e.generation != foothold_generation_) continue;
    std::size_t i = StanceKeyHash::mix(e.key) & mask;
    while (foothold_slots_[i].generation == foothold_generation_) i = (i + 1) & mask;
    foothold_slots_[i] = e;
  }
}

bool growth_fits(double now, double stop_at, double last_growth_s) {
  return now + 2.5 * last_growth_s + 2e-4 <= stop_at;
}

Foothold FootstepPlanner::foothold(const FootPose& f) const {
  return foothold(f, lattice_key(f));
}

Foothold FootstepPlanner::foothold(const FootPose& f, std::uint64_t key) const {
  // Doubling rehashes the whole cache (20 ms at 10^6 entries). During a search it happens only
  // where growth_fits() places it before the search's stop; otherwise the cache may fill to 7/8,
  // and beyond that a foothold is computed and not kept.
  if (2 * (foothold_count_ + 1) > foothold_slots_.size()) {
    const double now = std::isinf(growth_stop_at_) ? 0.0 : clock_();
    if (!std::isinf(growth_stop_at_) && !growth_fits(now, growth_stop_at_, foothold_growth_s_)) {
      if (8 * (foothold_count_ + 1) > 7 * foothold_slots_.size())
        return terrain_.foothold(f, robot_);
    } else {
      grow_footholds();
      if (!std::isinf(growth_stop_at_)) foothold_growth_s_ = clock_() - now;
    }
  }
  const std::size_t mask = foothold_slots_.size() - 1;
  std::size_t i = StanceKeyHash::mix(key) & mask;
  while (foothold_slots_[i].generation == foothold_generation_) {
    const FootholdSlot& e = foothold_slots_[i];
    if (e.key == key)
      return {(e.flags & 1) != 0, double(e.z), foothold_reasons_[e.reason], (e.flags & 2) != 0};
    i = (i + 1) & mask;
  }
  const Foothold fh = terrain_.foothold(f, robot_);
  std::size_t reason = 0;
  while (reason < foothold_reasons_.size() && foothold_reasons_[reason] != fh.reason) ++reason;
  if (reason == foothold_reasons_.size()) {
    if (reason > 255) return fh;  // never: Terrain has a handful of reasons
    foothold_reasons_.push_back(fh.reason);
  }
  foothold_slots_[i] = {key, static_cast<float>(fh.z), foothold_generation_,
                        static_cast<std::uint8_t>((fh.ok ? 1 : 0) | (fh.uneven ? 2 : 0)),
                        static_cast<std::uint8_t>(reason)};
  ++foothold_count_;
  return fh;
}

StepCosts FootstepPlanner::step_costs() const {
  return {options_.step_cost, options_.turn_cost, options_.side_cost, options_.goal_tolerance_xy,
          options_.goal_tolerance_theta};
}

Status FootstepPlanner::set_goal(const Stance& goal_in) {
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
    forget_footholds();
  const double t0 = clock_();
  const std::vector<Vec2> points = {{goal.left.x, goal.left.y}, {goal.right.x, goal.right.y}};
  if (!has_goal_) {
    // By default the lattice's spacing; with the heading field the map's own cells, since its wall
    // test reads the field's value range per block and coarse cells widen those (on the cluttered
    // benchmark map, 2 cm cells under 4 cm blocks took 3x the expansions).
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

void FootstepPlanner::terrain_changed(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                                      std::uint32_t j1) {
  terrain_.refresh(i0, j0, i1, j1);
  forget_footholds();  // cheap to refill; exactness over cleverness
  heading_stale_ = true;
  if (!has_goal_) return;
  const double t0 = clock_();
  field_.update_cells(terrain_, i0, j0, i1, j1);
  upkeep_s_ = clock_() - t0;
}

Status FootstepPlanner::update_maps(const OccupancyGrid* occupancy, const HeightMap* heights) {
  OccupancyGrid* occ = terrain_.mutable_occupancy();
  HeightMap* hm = terrain_.mutable_heights();
  if ((occupancy != nullptr) != (occ != nullptr) || (heights != nullptr) != (hm != nullptr))
    return make_error("planner: update_maps needs the same kinds of map the planner was made with");
  auto same = [](const GridSpec& a, const GridSpec& b) {
    return a.x0 == b.x0 && a.y0 == b.y0 && a.resolution == b.resolution && a.width == b.width &&
           a.height == b.height;
  };
  if ((occupancy && !same(occupancy->grid, occ->grid)) ||
      (heights && !same(heights->grid, hm->grid)))
    return make_error("planner: update_maps needs maps on the planner's grids");
  const GridSpec& g = terrain_.primary_grid();
  std::uint32_t i0 = g.width, j0 = g.height, i1 = 0, j1 = 0;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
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

double FootstepPlanner::steps_to_pose_lower_bound(double distance, double turn,
                                                  bool same_foot) const {
  // Each step moves the last-placed foot's heading by at most max_turn_. To a pose of the same
  // foot: two steps move that foot at most reach2_, and any move at all takes two. To a pose of
  // the other foot: at least one step, the first placing it within reach_. Rounding the counts up
  // to whole steps of the right parity would be tighter, but flat over wide regions, and a search
  // on such plateaus wanders (thousands of expansions for a detour): they stay fractional.
  const double by_turn = max_turn_ > 0 ? turn / max_turn_ : 0.0;
  double n = 0;
  if (same_foot) {
    n = std::max(2.0 * distance / reach2_, by_turn);
    if (distance > 1e-9 || turn > 1e-9) n = std::max(n, 2.0);
  } else {
    n = std::max({1.0, 1.0 + 2.0 * std::max(0.0, distance - reach_) / reach2_, by_turn});
  }
  return options_.step_cost * n;
}

void FootstepPlanner::settle_heuristic(const Stance& s) {
  if (!has_goal_) return;  // no field yet
  const double t0 = clock_();
  field_.settle_around(s.left.x, s.left.y);
  field_.settle_around(s.right.x, s.right.y);
  if (options_.heading_heuristic) {
    reseed_heading();
    heading_.settle_around(heading_state(s.support, lattice_key(s.foot(s.support))));
  }
  upkeep_s_ += clock_() - t0;
}

void FootstepPlanner::settle_heuristic_fully() {
  if (!has_goal_) return;
  field_.settle(kInf);
  if (options_.heading_heuristic) {
    reseed_heading();
    heading_.settle(kInf);
  }
}

std::uint32_t FootstepPlanner::heading_state(Foot placed_last, std::uint64_t key) const {
  const long i = key_i(key) - heading_i0_, j = key_j(key) - heading_j0_;
  const long m = heading_m_;
  if (heading_.empty() || i < 0 || j < 0 || i >= long(heading_.blocks_x()) * m ||
      j >= long(heading_.blocks_y()) * m)
    return std::numeric_limits<std::uint32_t>::max();
  return heading_.state(static_cast<std::uint32_t>(i / m), static_cast<std::uint32_t>(j / m),
                        std::uint32_t(placed_last) * options_.heading_bins +
                            static_cast<std::uint32_t>((key >> 48) & 0x7FFF));
}

double FootstepPlanner::heading_value(Foot placed_last, std::uint64_t key) const {
  const std::uint32_t st = heading_state(placed_last, key);
  return st == std::numeric_limits<std::uint32_t>::max() ? -1.0 : heading_.value(st);
}

std::vector<HeadingField::Range> FootstepPlanner::heading_block_ranges(long m, std::uint32_t bx,
                                                                       std::uint32_t by) {
  const GridSpec& g = terrain_.primary_grid();
  const double q = options_.lattice_xy;
  // A state's sole centre stands on a standable cell: per block, the range of the distance
  // field's values over such cells that reach into it (settled everywhere first, so that the
  // ranges separate what walls separate), for the moves' wall test. A cell counts for every block
  // its square's bounding box in the lattice frame touches: a superset of the lattice points in it,
  // which only widens a range, and costs a pass over the map's cells rather than over its lattice
  // points (the real map's 58 m x 53 m at 1 cm are 31 M of them). None of finite value: the block
  // is closed (no state there reaches the goal).
  field_.settle(kInf);
  std::vector<HeadingField::Range> ranges(std::size_t(bx) * by);
  // The cell's corners relative to its lower-left one, in lattice cells along u and v.
  const double side = g.resolution / q;
  const double du[4] = {0, lattice_cos_ * side, lattice_sin_ * side,
                        (lattice_cos_ + lattice_sin_) * side};
  const double dv[4] = {0, -lattice_sin_ * side, lattice_cos_ * side,
                        (lattice_cos_ - lattice_sin_) * side};
  const double du_lo = *std::min_element(du, du + 4), du_hi = *std::max_element(du, du + 4);
  const double dv_lo = *std::min_element(dv, dv + 4), dv_hi = *std::max_element(dv, dv + 4);
  for (std::uint32_t cj = 0; cj < g.height; ++cj) {
    for (std::uint32_t ci = 0; ci < g.width; ++ci) {
      if (!terrain_.standable_cell(ci, cj)) continue;
      const double d = field_.cell_value(ci, cj);
      if (!std::isfinite(d)) continue;
      const FootPose corner =
          to_lattice_frame({g.x0 + ci * g.resolution, g.y0 + cj * g.resolution, 0});
      const double u = corner.x / q, v = corner.y / q - lattice_row_offset_;
      // The lattice points inside that box (its edges included, a hair wider).
      const long i_lo = std::lround(std::ceil(u + du_lo - 1e-9)) - heading_i0_;
      const long i_hi = std::lround(std::floor(u + du_hi + 1e-9)) - heading_i0_;
      const long j_lo = std::lround(std::ceil(v + dv_lo - 1e-9)) - heading_j0_;
      const long j_hi = std::lround(std::floor(v + dv_hi + 1e-9)) - heading_j0_;
      if (i_hi < i_lo || j_hi < j_lo) continue;
      for (long bj = std::max(0l, floor_div(j_lo, m));
           bj <= std::min(long(by) - 1, floor_div(j_hi, m)); ++bj) {
        for (long bi = std::max(0l, floor_div(i_lo, m));
             bi <= std::min(long(bx) - 1, floor_div(i_hi, m)); ++bi) {
          HeadingField::Range& r = ranges[std::size_t(bj) * bx + std::size_t(bi)];
          r.lo = std::min(r.lo, d);
          r.hi = std::max(r.hi, d);
        }
      }
    }
  }
  return ranges;
}

std::vector<std::vector<HeadingMove>> FootstepPlanner::heading_moves(long m,
                                                                     double& min_cost) const {
  const std::uint32_t bins = options_.heading_bins;
  const double q = options_.lattice_xy;
  // The field's headings are (foot placed last, bin): support * bins + b. Keeping the foot makes
  // the relaxed robot alternate its feet as the real one does; without it, it walked sideways
  // through every gap at a stance width a step, never turning (0.37 of the cluttered map's cost
  // from the start, against 0.61 with it, in 8 cm blocks). Each lattice step from bin b moves the
  // sole centre by its exact offset of (di, dj) cells: from the m x m points of a block it lands
  // in one or two blocks along each axis (one when m = 1: then the relaxation keeps the
  // positions exactly).
  std::vector<std::vector<HeadingMove>> moves(2 * bins);
  const std::size_t n = robot_.steps.size();
  min_cost = kInf;
  for (const Foot support : {Foot::Left, Foot::Right}) {
    for (std::uint32_t b = 0; b < bins; ++b) {
      std::vector<HeadingMove>& out = moves[std::size_t(support) * bins + b];
      const std::uint32_t landing_base = std::uint32_t(other(support)) * bins;
      const LatticeStep* steps = &lattice_steps_[(std::size_t(support) * bins + b) * n];
      for (std::size_t s = 0; s < n; ++s) {
        const LatticeStep& st = steps[s];
        if (!st.ok) continue;
        min_cost = std::min(min_cost, st.cost);
        const double max_gap =
            field_.max_value_difference(q * std::hypot(double(st.di), double(st.dj)) + 1e-9);
        for (long dj = floor_div(st.dj, m); dj <= floor_div(st.dj + m - 1, m); ++dj) {
          for (long di = floor_div(st.di, m); di <= floor_div(st.di + m - 1, m); ++di) {
            out.push_back(
                {std::int32_t(di), std::int32_t(dj), landing_base + st.bin, st.cost, max_gap});
          }
        }
      }
    }
  }
  for (std::vector<HeadingMove>& out : moves) {
    std::sort(out.begin(), out.end(), [](const HeadingMove& a, const HeadingMove& c) {
      return std::tie(a.di, a.dj, a.to_bin, a.cost) < std::tie(c.di, c.dj, c.to_bin, c.cost);
    });
    // One move per (block offset, landing bin): the cheapest cost and the widest gap of any
    // step that makes it (a superset of each, so still a relaxation).
    std::vector<HeadingMove> merged;
    for (const HeadingMove& mv : out) {
      if (!merged.empty() && merged.back().di == mv.di && merged.back().dj == mv.dj &&
          merged.back().to_bin == mv.to_bin) {
        merged.back().max_gap = std::max(merged.back().max_gap, mv.max_gap);
      } else {
        merged.push_back(mv);  // sorted: the cheapest comes first
      }
    }
    out = std::move(merged);
  }
  if (!std::isfinite(min_cost)) min_cost = options_.step_cost;
  return moves;
}

void FootstepPlanner::reseed_heading() {
  if (!heading_stale_ || !has_goal_) return;
  const GridSpec& g = terrain_.primary_grid();
  const std::uint32_t bins = options_.heading_bins;
  const double q = options_.lattice_xy;
  // The blocks are squares of m x m lattice cells in the lattice's own frame (the map's, or with
  // the table the goal's), over the map's bounding box there: a state's block is then its lattice
  // indices divided by m, and a step's offset is a whole number of cells.
  double u_lo = kInf, u_hi = -kInf, v_lo = kInf, v_hi = -kInf;
  for (const double x : {g.x0, g.x0 + g.width * g.resolution}) {
    for (const double y : {g.y0, g.y0 + g.height * g.resolution}) {
      const FootPose l = to_lattice_frame({x, y, 0});
      u_lo = std::min(u_lo, l.x);
      u_hi = std::max(u_hi, l.x);
      v_lo = std::min(v_lo, l.y);
      v_hi = std::max(v_hi, l.y);
    }
  }
  heading_i0_ = std::lround(std::floor(u_lo / q)) - 1;
  heading_j0_ = std::lround(std::floor(v_lo / q - lattice_row_offset_)) - 1;
  const long ni = std::lround(std::ceil(u_hi / q)) + 1 - heading_i0_ + 1;
  const long nj = std::lround(std::ceil(v_hi / q - lattice_row_offset_)) + 1 - heading_j0_ + 1;
  long m = std::max(1l, std::lround(options_.heading_cell / q));
  auto blocks = [&](long mm) {
    return double((ni + mm - 1) / mm) * double((nj + mm - 1) / mm);
  };
  while (blocks(m) * 2 * bins > double(options_.heading_max_states)) ++m;
  heading_m_ = static_cast<std::uint32_t>(m);
  const std::uint32_t bx = static_cast<std::uint32_t>((ni + m - 1) / m);
  const std::uint32_t by = static_cast<std::uint32_t>((nj + m - 1) / m);
  double min_cost = 0;
  const std::vector<std::vector<HeadingMove>> moves = heading_moves(m, min_cost);
  heading_.reset(bx, by, 2 * bins, heading_block_ranges(m, bx, by), moves, min_cost);
  // The goal states: a lattice foot within the goal tolerance of its goal foot (the goal test's
  // first half), at cost 0.
  const double tol = options_.goal_tolerance_xy + 1e-9;
  for (const Foot f : {Foot::Left, Foot::Right}) {
    const FootPose& gf = goal_.foot(f);
    const FootPose l = to_lattice_frame(gf);
    const long i_lo = std::lround(std::floor((l.x - tol) / q)) - 1;
    const long i_hi = std::lround(std::ceil((l.x + tol) / q)) + 1;
    const long j_lo = std::lround(std::floor((l.y - tol) / q - lattice_row_offset_)) - 1;
    const long j_hi = std::lround(std::ceil((l.y + tol) / q - lattice_row_offset_)) + 1;
    for (std::uint32_t b = 0; b < bins; ++b) {
      if (std::abs(wrap_angle(bin_theta_[b] - gf.theta)) > options_.goal_tolerance_theta + 1e-9)
        continue;
      for (long j = j_lo; j <= j_hi; ++j) {
        for (long i = i_lo; i <= i_hi; ++i) {
          const double u = double(i) * q, v = (double(j) + lattice_row_offset_) * q;
          if (std::hypot(u - l.x, v - l.y) > tol) continue;
          const long bi = i - heading_i0_, bj = j - heading_j0_;
          if (bi < 0 || bj < 0 || bi >= ni || bj >= nj) continue;
          heading_.seed(std::uint32_t(bi / m), std::uint32_t(bj / m), std::uint32_t(f) * bins + b);
        }
      }
    }
  }
  heading_stale_ = false;
}

double FootstepPlanner::h(const Stance& s) const {
  const FootPose& foot = s.foot(s.support);
  if (on_lattice(foot)) return h_lattice(s, lattice_key(foot));
  // Off the lattice (a start or seed the goal's new frame left off it): the reach that allows for
  // rounding anywhere, and no table.
  return h_core(s, std::cos(foot.theta), std::sin(foot.theta), step_reach(), -1.0);
}

double FootstepPlanner::h_lattice(const Stance& s, std::uint64_t key) const {
  const std::size_t b = (key >> 48) & 0x7FFF;
  const double heading = heading_in_use() ? heading_value(s.support, key) : -1.0;
  if (!free_space_goal_) return h_core(s, bin_cos_[b], bin_sin_[b], step_reach(), heading);
  // A state on the goal-frame lattice gets the lattice's exact reach and the free-space table.
  const double table = free_space_->at(s.support, key_i(key), key_j(key), static_cast<long>(b));
  return h_core(s, bin_cos_[b], bin_sin_[b], lattice_reach_, std::max(table, heading));
}

double FootstepPlanner::h_core(const Stance& s, double c, double sn, const StepReach& reach,
                               double table) const {
  const Foot last = s.support;
  const FootPose& foot = s.foot(last);
  const double field = field_.lower_bound(foot.x, foot.y);
  if (!std::isfinite(field)) return kInf;
  // Step counts (free_space_cost.h): over the straight distance to the nearer goal sole, the
  // virtual midpoint's distance and the turn left, each consistent; and over the distance field's
  // (which sees walls). The field is a grid metric: between two sole centres a step apart, L <= R1
  // (a segment no wall crosses: the legs' test), its bound changes by at most 1.06 L plus four
  // cells (the octile path along the segment's cells over the grid factor, and a cell at each
  // end). Counted over that, it stays consistent too, so weighted A* keeps its bound without
  // re-expansions. The larger of those and the free-space table where it applies (`table`, < 0
  // where not).
  auto dist2 = [](double dx, double dy) {
    return dx * dx + dy * dy;
  };
  const double straight =
      std::sqrt(std::min(dist2(foot.x - goal_.left.x, foot.y - goal_.left.y),
                         dist2(foot.x - goal_.right.x, foot.y - goal_.right.y)));
  const double turn = std::abs(wrap_angle(foot.theta - goal_.foot(last).theta));
  const double cell = field_.resolution();
  const double by_field = options_.step_cost * std::max(0.0, field - options_.goal_tolerance_xy) /
                          (1.06 * reach.one + 4 * cell);
  // The virtual midpoint (virtual_midpoint(), with the heading's cosine and sine given).
  const double k = (last == Foot::Left ? 0.5 : -0.5) * robot_.stance_width;
  const double mx = foot.x + k * sn, my = foot.y - k * c;
  const double mid = std::sqrt(std::min(dist2(mx - goal_mid_[0].x, my - goal_mid_[0].y),
                                        dist2(mx - goal_mid_[1].x, my - goal_mid_[1].y)));
  return std::max(
      {steps_lower_bound_within(straight, mid, turn, step_costs(), reach, mid_tolerance_), by_field,
       table});
}

bool FootstepPlanner::within_goal_tolerance(const Stance& s, Foot f) const {
  const FootPose& a = s.foot(f);
  const FootPose& b = goal_.foot(f);
  const double tol = options_.goal_tolerance_xy + 1e-9;  // every expansion asks: no hypot()
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) <= tol * tol &&
         std::abs(wrap_angle(a.theta - b.theta)) <= options_.goal_tolerance_theta + 1e-9;
}

bool FootstepPlanner::at_goal(const Stance& s) const {
  return within_goal_tolerance(s, Foot::Left) && within_goal_tolerance(s, Foot::Right);
}

std::string FootstepPlanner::stand(Stance& s) const {
  for (Foot f : {Foot::Left, Foot::Right}) {
    const Foothold fh = terrain_.foothold(s.foot(f), robot_);
    if (!fh.ok && !fh.uneven)  // the robot stands where it stands: see Foothold::uneven
      return std::string("the ") + to_string(f) + " foot cannot stand there: " + fh.reason;
    s.z(f) = fh.z;
  }
  return {};
}

Result<Stance> FootstepPlanner::lattice_stance(const Stance& in) const {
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

std::vector<std::pair<Stance, double>> FootstepPlanner::successors(const Stance& s) const {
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

bool FootstepPlanner::can_close(const Stance& s, Footstep* closing, int& count,
                                double& cost) const {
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
  // Not with the heading field, which has no states for it. (Seeding the field with them at two
  // steps kept it admissible, but it guided the cluttered map's zig-zag worse: 79 k expansions
  // against 41 k, and the lab's ε = 3 plan 3.1 k against 2.0 k.)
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

FootstepPlanner::SupportFrame FootstepPlanner::support_frame(const Stance& from) const {
  const Foot support = from.support;
  const FootPose& stand = from.foot(support);
  SupportFrame f;
  f.c = std::cos(stand.theta);
  f.s = std::sin(stand.theta);
  f.stand_sole = sole_of(stand, robot_);
  f.lift_sole = sole_of(from.foot(other(support)), robot_);
  return f;
}

FootPose FootstepPlanner::landing(const Stance& from, const SupportFrame& frame,
                                  const StepDelta& step) const {
  return snap(apply_step(from.foot(from.support), from.support, step, frame.c, frame.s));
}

bool FootstepPlanner::transition(const Stance& from, const SupportFrame& frame,
                                 const FootPose& landed, Stance& to, double& cost) const {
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

bool FootstepPlanner::step_valid(const Stance& from, const Footstep& to, double* cost) const {
  return step_valid(from, support_frame(from), to, cost);
}

bool FootstepPlanner::step_valid(const Stance& from, const SupportFrame& frame, const Footstep& to,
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

bool FootstepPlanner::landing_clear(const Stance& from, const SupportFrame& frame,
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

template <class Skip, class Visit, class Prefetch>
void FootstepPlanner::expand(const Stance& from, const std::uint64_t* support_key, Skip&& skip,
                             Visit&& visit, Prefetch&& prefetch) const {
  const Foot swing = other(from.support);
  const SupportFrame frame = support_frame(from);
  auto land_on = [&](const FootPose& landed, double z) {
    Stance next = from;
    next.support = swing;
    next.foot(swing) = landed;
    next.z(swing) = z;
    return next;
  };
  if (!support_key) {
    for (const StepDelta& step : robot_.steps) {
      const FootPose landed = landing(from, frame, step);
      const std::uint64_t key = lattice_key(landed);
      if (skip(key)) continue;
      Stance next;
      double cost = 0;
      if (transition(from, frame, landed, next, cost)) visit(next, cost, key);
    }
    return;
  }
  // On the lattice: each step's landing key in integers, its envelope, overlap and cost looked up.
  const std::uint64_t k = *support_key;
  const std::uint64_t i = k & 0xFFFFFFull, j = (k >> 24) & 0xFFFFFFull;
  const std::size_t b = (k >> 48) & 0x7FFF;
  const std::size_t n = robot_.steps.size();
  const LatticeStep* steps =
      &lattice_steps_[(std::size_t(from.support) * options_.heading_bins + b) * n];
  auto landing_key = [&](const LatticeStep& st) {
    return ((i + std::uint64_t(std::int64_t(st.di))) & 0xFFFFFFull) |
           (((j + std::uint64_t(std::int64_t(st.dj))) & 0xFFFFFFull) << 24) |
           (std::uint64_t(st.bin) << 48);
  };
  const std::size_t foothold_mask = foothold_slots_.size() - 1;
  for (std::size_t s = 0; s < n; ++s) {
    if (!steps[s].ok) continue;
    const std::uint64_t key = landing_key(steps[s]);
    prefetch(key);
    if (!foothold_slots_.empty())
      __builtin_prefetch(&foothold_slots_[StanceKeyHash::mix(key) & foothold_mask]);
  }
  for (std::size_t s = 0; s < n; ++s) {
    const LatticeStep& st = steps[s];
    if (!st.ok) continue;
    const std::uint64_t key = landing_key(st);
    if (skip(key)) continue;
    const FootPose landed = lattice_pose(key);
    const std::array<Vec2, 4> land = foot_corners(landed, robot_.foot_length, robot_.foot_width,
                                                  bin_cos_[st.bin], bin_sin_[st.bin]);
    const Foothold fh = foothold(landed, key);
    if (!landing_clear(from, frame, landed, land, fh)) continue;
    visit(land_on(landed, fh.z), st.cost, key);
  }
}

struct FootstepPlanner::StanceGoal {
  const FootstepPlanner& p;
  // Whether the search may end once its plan is proven within epsilon (stop_once_proven): not in
  // an anytime round after the first, whose point is a better plan rather than a quick one.
  bool may_stop_early = true;
  // h, and the term w added to g to order OPEN: here epsilon h.
  // `key`: the last-placed foot's lattice key when the state lies on the lattice, else null.
  void estimate(const Stance& s, const std::uint64_t* key, double epsilon, double& h,
                double& w) const {
    h = key ? p.h_lattice(s, *key) : p.h(s);
    w = epsilon * h;
  }
  bool close(const Stance& s, std::vector<Footstep>* steps, double& cost) const {
    Footstep closing[2];
    int count = 0;
    if (!p.can_close(s, closing, count, cost)) return false;
    if (steps) steps->assign(closing, closing + count);
    return true;
  }
  double bound(double epsilon) const { return epsilon; }
};

// The goal of a repair: a stance from which the robot can step onto the previous plan's valid
// tail, that is take the tail's next footstep exactly as planned (a target), and the one after
// it, each checked and costed from where the detour really ends (each inside the library's
// envelope, as a closing step is); from there on the stances are the old ones and the rest of
// the tail closes the plan. The detour ends wherever its last foot lets the other reach the
// target footstep, an envelope's worth of poses. (Asking instead for the last foot within the goal
// tolerance of the tail's own pose of that foot, a disk of 5 cm and 10 degrees, left the search on
// a plateau of near misses: on the lab's obstacle replan 290 of the repair's 411 expansions.)
// The heuristic is the fewest steps that put the other foot onto the nearest target footstep
// (over the larger of the straight and the field's distance, so that it leads around the blockage
// rather than flooding the floor in front of it) plus the tail's cost after it. It bounds detours
// of library steps; the step onto the target may reach into the envelope's corners, past the
// library's reach or turn, where it can count a step too many. No bound rests on it: a repaired
// plan costs at least as much as the best plan to the goal stance, and replan() measures its
// bound against h(current).
struct FootstepPlanner::RejoinGoal {
  struct Target {
    Foot foot;            // of the foot placed last before the target footstep
    FootPose pose;        // the target footstep: the tail's step `next`, of the other foot
    std::size_t next;     // the tail's step that leaves this stance
    std::size_t checked;  // the tail's steps from `next` on that are re-checked (1 or 2)
    double rest_cost;     // of the tail after those
    double field_value;   // the distance field's value at the target (DistanceField::value_at)
  };
  const FootstepPlanner& p;
  static constexpr bool may_stop_early = true;  // at its first plan (search())
  std::vector<Footstep> tail;                   // the previous plan from the first target's step on
  std::vector<Target> targets;
  // The farthest a landing inside the library's envelope (step_valid) lies from the support foot:
  // a target footstep farther than this from the last-placed foot cannot be stepped onto.
  double envelope_radius = 0;
  // Only the estimated part (the steps onto a target) is weighted by epsilon, not the tail's
  // known cost: weighting that too would draw a weighted search to the targets nearest the goal,
  // however long the way round to them. w <= epsilon h still holds (take the target that gives
  // h), which is all the weighted bound needs.
  void estimate(const Stance& s, const std::uint64_t*, double epsilon, double& h, double& w) const {
    const FootPose& f = s.foot(s.support);
    // The state's field value once, each target's kept: this was a third of a repair's time.
    const double here = p.field_.value_at(f.x, f.y);
    h = w = kInf;
    for (const Target& t : targets) {
      const double dx = f.x - t.pose.x, dy = f.y - t.pose.y;
      const double apart = std::max(std::sqrt(dx * dx + dy * dy),
                                    p.field_.separation_from_values(here, t.field_value));
      const double turn = std::abs(wrap_angle(f.theta - t.pose.theta));
      // The step onto the target is the first of the checked ones: it is in the lower bound.
      const double steps = p.steps_to_pose_lower_bound(apart, turn, s.support != t.foot) +
                           static_cast<double>(t.checked - 1) * p.options_.step_cost;
      h = std::min(h, steps + t.rest_cost);
      w = std::min(w, epsilon * steps + t.rest_cost);
    }
  }
  bool close(const Stance& s, std::vector<Footstep>* steps, double& cost) const {
    const FootPose& f = s.foot(s.support);
    const Target* chosen = nullptr;
    const double reach2 = envelope_radius * envelope_radius;
    for (const Target& t : targets) {
      const double dx = f.x - t.pose.x, dy = f.y - t.pose.y;
      if (t.foot != s.support || dx * dx + dy * dy > reach2) continue;
      Stance at = s;
      double c = t.rest_cost;
      bool ok = true;
      for (std::size_t i = t.next; ok && i < t.next + t.checked; ++i) {
        double step_cost = 0;
        ok = p.step_valid(at, tail[i], &step_cost);
        c += step_cost;
        take_step(at, tail[i]);
      }
      if (ok && (!chosen || c < cost)) {
        chosen = &t;
        cost = c;
      }
    }
    if (!chosen) return false;
    if (steps) steps->assign(tail.begin() + static_cast<std::ptrdiff_t>(chosen->next), tail.end());
    return true;
  }
  double bound(double) const { return kInf; }
};

template <class Goal>
PlanResult FootstepPlanner::search(const Goal& goal, const Stance& start,
                                   const std::vector<std::pair<Stance, double>>& seeds,
                                   double incumbent_cost, double epsilon, double t0,
                                   std::size_t expansion_cap) const {
  PlanResult out;
  out.start = start;
  std::vector<SearchNode>& nodes = tables_.nodes;
  std::vector<SearchSlot>& slots = tables_.slots;
  std::vector<OpenEntry>& open = tables_.open;
  nodes.clear();
  open.clear();
  // Every search starts on a small index (the first 4096 slots: a small search stays in cache
  // however large an earlier one made the buffer) under a new generation, and each doubling moves
  // the live slots into the spare buffer under the next one.
  std::size_t index_size = 1u << 12;
  if (slots.size() < index_size) slots.resize(index_size);
  std::uint64_t generation = ++tables_.generation;
  auto slot_of = [&](const StanceKey& k) -> SearchSlot& {
    const std::size_t mask = index_size - 1;
    std::size_t s = StanceKeyHash{}(k)&mask;
    while (slots[s].generation == generation && !(slots[s].key == k)) s = (s + 1) & mask;
    return slots[s];
  };
  // The search stops a little before the deadline, to build the result (well under a
  // millisecond: its tables are kept, not freed) and to leave the deadline's 1 ms of slack.
  const double stop_at = options_.deadline_s - std::min(0.0015, 0.05 * options_.deadline_s);
  // Growing a table (copying it, faulting in twice its pages) takes milliseconds at 10^5-10^6
  // states; a growth that growth_fits() does not place before stop_at ends the search instead.
  growth_stop_at_ = t0 + stop_at;  // for the foothold cache
  struct GrowthWindowEnd {
    double& stop_at;
    ~GrowthWindowEnd() { stop_at = std::numeric_limits<double>::infinity(); }
  } growth_window_end{growth_stop_at_};
  bool out_of_time = false;  // a needed growth would have run past stop_at
  auto grow_timed = [&](double& last_growth_s, auto&& grow) {
    const double now = clock_();
    if (!growth_fits(now - t0, stop_at, last_growth_s)) return false;
    grow();
    last_growth_s = clock_() - now;
    return true;
  };
  auto grow_nodes = [&] {
    nodes.reserve(std::max<std::size_t>(1u << 12, 2 * nodes.capacity()));
  };
  auto grow_open = [&] {
    open.reserve(std::max<std::size_t>(1u << 12, 2 * open.capacity()));
  };
  if (tables_.nodes_wanted && grow_timed(tables_.nodes_growth_s, grow_nodes))
    tables_.nodes_wanted = false;
  if (tables_.open_wanted && grow_timed(tables_.open_growth_s, grow_open))
    tables_.open_wanted = false;
  auto grow_index = [&] {
    std::vector<SearchSlot>& spare = tables_.spare;
    const std::uint64_t from = generation;
    generation = ++tables_.generation;
    const std::size_t old_size = index_size;
    index_size *= 2;
    if (spare.size() < index_size) spare.resize(index_size);
    spare.swap(slots);
    for (std::size_t i = 0; i < old_size; ++i) {
      if (spare[i].generation != from) continue;
      SearchSlot e = spare[i];
      e.generation = generation;
      slot_of(e.key) = e;
    }
  };
  auto push_open = [&](const OpenEntry& e) {
    if (open.size() == open.capacity() && !grow_timed(tables_.open_growth_s, grow_open)) {
      tables_.open_wanted = out_of_time = true;
      return;
    }
    open.push_back(e);
    std::push_heap(open.begin(), open.end(), std::greater<OpenEntry>{});
  };
  constexpr std::uint64_t kGoalEntry = 1ull << 40;

  auto foot_bits = [&](const FootPose& f) {
    return lattice_key(f);
  };
  auto key_of = [&](const Stance& s) {
    return StanceKey{foot_bits(s.foot(s.support)) | (std::uint64_t(s.support) << 63),
                     options_.stance_states ? foot_bits(s.foot(other(s.support))) : 0};
  };
  // The proven bound (after ARA*, Likhachev et al. 2003): every optimal plan has a state that is
  // either on OPEN with its optimal g, or closed with a worse g when a step reached it at its
  // optimal g (weighted A* drops that improvement: ARA*'s INCONS), or was not kept because it
  // could not beat the incumbent. So the least of g + h over OPEN, of those dropped improvements
  // (`dropped_min`) and the incumbent's cost is a lower bound on the optimal cost, and a plan
  // found is within its cost over that of optimal: often well inside epsilon. A successor skipped
  // unchecked because its state is closed (below) counts with g + step_cost, less than or equal to
  // what the step would have given.
  double dropped_min = incumbent_cost;
  constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
  // Adds or improves a state; returns its node, or -1 when it is dead (unreachable goal, or it
  // cannot beat the incumbent).
  // `lattice`: the last-placed foot's lattice key, when the caller knows it lies on the lattice.
  auto add = [&](const Stance& s, double g, std::uint32_t parent,
                 const std::uint64_t* lattice) -> std::int64_t {
    const StanceKey k =
        lattice ? StanceKey{*lattice | (std::uint64_t(s.support) << 63),
                            options_.stance_states ? foot_bits(s.foot(other(s.support))) : 0}
                : key_of(s);
    SearchSlot& slot = slot_of(k);
    if (slot.generation == generation) {
      const std::uint32_t found = slot.id;
      if (g >= slot.g) return found;
      // Weighted A* keeps its bound without re-expansions, the heuristic being consistent (h()),
      // and re-expanding closed states costs far more than it gains (docs/PERFORMANCE.md). The
      // improvement is dropped, but it still counts toward the proven bound (below).
      if (slot.closed && epsilon > 1.0) {
        dropped_min = std::min(dropped_min, g + nodes[found].h);
        return found;
      }
      SearchNode& n = nodes[found];
      n.g = slot.g = g;
      n.parent = parent;
      n.stance = s;  // reached more cheaply, possibly from another stance
      n.closed = slot.closed = false;
      push_open({g + n.w, g, found});
      return found;
    }
    double hv = 0, wv = 0;
    goal.estimate(s, lattice, epsilon, hv, wv);
    if (!std::isfinite(hv)) return -1;
    if (g + hv >= incumbent_cost) return -1;  // cannot beat the plan we already have
    if (nodes.size() == nodes.capacity() && !grow_timed(tables_.nodes_growth_s, grow_nodes)) {
      tables_.nodes_wanted = out_of_time = true;
      return -1;
    }
    nodes.push_back({s, k, g, hv, wv, parent, false, lattice != nullptr});
    const std::uint32_t id = static_cast<std::uint32_t>(nodes.size() - 1);
    // The index doubles at half full; when that does not fit before the stop it may fill to 7/8,
    // and then the search ends.
    if (2 * nodes.size() > index_size && !grow_timed(tables_.slots_growth_s, grow_index) &&
        8 * nodes.size() > 7 * index_size) {
      out_of_time = true;
    }
    slot_of(k) = {k, g, generation, id, false};  // the slot found above, unless the index grew
    push_open({g + wv, g, id});
    return id;
  };

  // A start or seed lies on the lattice unless the goal's new frame moved the lattice off it.
  auto add_given = [&](const Stance& s, double g, std::uint32_t parent) {
    const FootPose& f = s.foot(s.support);
    const std::uint64_t key = lattice_key(f);
    return add(s, g, parent, on_lattice(f) ? &key : nullptr);
  };
  std::int64_t chain = add_given(start, 0.0, kNoParent);
  // Seeds are the stances along the still-valid part of the previous plan, each the child of the
  // one before, so a search that continues from the last seed yields a whole plan.
  for (const auto& [s, g] : seeds) {
    if (chain < 0) break;
    chain = add_given(s, g, static_cast<std::uint32_t>(chain));
  }

  std::uint32_t best = 0;  // the node closest to the goal, for a partial plan
  std::int64_t goal_node = -1;
  // The lower bound on the optimal cost above, over what OPEN holds now (one scan).
  auto lower_bound_now = [&](double lower) {
    for (const OpenEntry& e : open) {
      if (e.id & kGoalEntry) {
        lower = std::min(lower, e.g);
        continue;
      }
      const SearchNode& n = nodes[e.id];
      if (!n.closed && e.g == n.g) lower = std::min(lower, n.g + n.h);
    }
    return lower;
  };
  // Weighted A* pops a plan only once no state has a smaller g + epsilon h, and near a goal that
  // h undercounts (the last turn and the closing steps) that is most of its expansions. The
  // cheapest plan queued so far is within epsilon of optimal as soon as its cost is within
  // epsilon of the lower bound, which is checked when a cheaper plan is queued and then at
  // intervals of a quarter of OPEN's size (the scan's cost, a few per cent of the expansions').
  // A goal that proves no bound (a repair's: its caller checks the plan against the bound from
  // the start) takes the first plan queued.
  const bool proves_bound = std::isfinite(goal.bound(epsilon));
  const bool stop_within_bound =
      options_.stop_once_proven && goal.may_stop_early && (!proves_bound || epsilon > 1.0);
  std::int64_t queued_plan = -1;  // the cheapest plan queued: its node, and its cost
  double queued_plan_cost = kInf;
  std::size_t next_bound_check = 0;
  while (!open.empty()) {
    if (queued_plan >= 0 && !proves_bound) {
      goal_node = queued_plan;
      break;
    }
    if (queued_plan >= 0 && out.expansions >= next_bound_check) {
      const double lower = lower_bound_now(std::min(dropped_min, queued_plan_cost));
      if (queued_plan_cost <= epsilon * lower) {
        goal_node = queued_plan;
        break;
      }
      next_bound_check = out.expansions + std::max<std::size_t>(64, open.size() / 4);
    }
    const double elapsed = clock_() - t0;
    if (out_of_time || elapsed > stop_at) {
      out.deadline_hit = true;
      break;
    }
    if (options_.max_expansions > 0 && expansions_this_call_ >= options_.max_expansions) {
      out.deadline_hit = true;
      out.reason = "expansion budget (" + std::to_string(options_.max_expansions) +
                   ") spent before a complete plan; returning the best partial plan";
      break;
    }
    if (expansion_cap > 0 && out.expansions >= expansion_cap) {
      out.reason = "expansion cap (" + std::to_string(expansion_cap) + ") reached";
      break;
    }
    if (nodes.size() > options_.max_states) {
      out.reason = "memory bound reached (" + std::to_string(options_.max_states) + " states)";
      break;
    }
    std::pop_heap(open.begin(), open.end(), std::greater<OpenEntry>{});
    const OpenEntry top = open.back();
    open.pop_back();
    const double f = top.f;
    const std::uint64_t entry = top.id;
    if (entry & kGoalEntry) {
      // A whole plan (a stance that passed the goal test, plus its closing step) is the cheapest
      // thing left: done. Queuing plans instead of stopping at the first goal-test stance keeps
      // epsilon = 1 optimal, since closing steps differ in cost.
      goal_node = entry & ~kGoalEntry;
      break;
    }
    const std::uint32_t id = static_cast<std::uint32_t>(entry);
    SearchNode& n = nodes[id];
    if (n.closed || f > n.g + n.w + 1e-12) continue;  // stale entry
    n.closed = true;
    slot_of(n.key).closed = true;
    ++out.expansions;
    ++expansions_this_call_;
    if (n.h < nodes[best].h || (n.h == nodes[best].h && n.g < nodes[best].g)) best = id;
    double closing_cost = 0;
    if (goal.close(n.stance, nullptr, closing_cost) && n.g + closing_cost < incumbent_cost) {
      push_open({n.g + closing_cost, n.g + closing_cost, kGoalEntry | id});
      if (stop_within_bound && n.g + closing_cost < queued_plan_cost) {
        queued_plan = id;
        queued_plan_cost = n.g + closing_cost;
        next_bound_check = out.expansions;  // at the next turn of the loop
      }
    }
    const Stance here = n.stance;
    const double g = n.g;
    const std::uint64_t swing_bit = std::uint64_t(other(here.support)) << 63;
    const std::uint64_t here_key = n.key.a & ~(1ull << 63);
    // A landing whose state is already as cheap as this step could make it (every step costs at
    // least step_cost), or already expanded under weighted A* (no re-expansions), is skipped
    // before its foothold and swing are checked: most successors on a lattice are such.
    auto skip = [&](std::uint64_t key) {
      if (options_.stance_states) return false;
      const SearchSlot& known = slot_of(StanceKey{key | swing_bit, 0});
      if (known.generation != generation) return false;
      if (known.g <= g + options_.step_cost) return true;
      if (known.closed && epsilon > 1.0) {
        dropped_min = std::min(dropped_min, g + options_.step_cost + nodes[known.id].h);
        return true;
      }
      return false;
    };
    auto prefetch = [&](std::uint64_t key) {
      if (options_.stance_states) return;
      __builtin_prefetch(&slots[StanceKeyHash{}(StanceKey{key | swing_bit, 0}) & (index_size - 1)]);
    };
    expand(
        here, n.on_lattice ? &here_key : nullptr, skip,
        [&](const Stance& next, double cost, std::uint64_t key) { add(next, g + cost, id, &key); },
        prefetch);
  }
  out.states = nodes.size();

  auto extract = [&](std::uint32_t id) {
    std::vector<std::uint32_t> path;
    for (std::uint32_t c = id; c != kNoParent; c = nodes[c].parent) path.push_back(c);
    std::reverse(path.begin(), path.end());
    out.steps.clear();
    for (std::size_t k = 1; k < path.size(); ++k) {
      const Stance& s = nodes[path[k]].stance;
      out.steps.push_back({s.support, s.foot(s.support), s.z(s.support)});
    }
    out.cost = nodes[id].g;
  };
  if (goal_node >= 0) {
    const std::uint32_t id = static_cast<std::uint32_t>(goal_node);
    extract(id);
    std::vector<Footstep> closing;
    double closing_cost = 0;
    goal.close(nodes[id].stance, &closing, closing_cost);
    out.steps.insert(out.steps.end(), closing.begin(), closing.end());
    out.cost += closing_cost;
    out.status = PlanStatus::Found;
    out.bound = goal.bound(epsilon);
    if (std::isfinite(out.bound) && out.bound > 1.0) {
      // The popped plan itself is the cheapest entry OPEN had, so the lower bound is at most
      // its cost and the bound at least 1.
      const double lower = lower_bound_now(std::min(dropped_min, nodes[id].g + closing_cost));
      if (lower > 0) out.bound = std::min(out.bound, std::max(1.0, out.cost / lower));
    }
  } else if (out.deadline_hit || !out.reason.empty()) {
    extract(best);
    out.status = PlanStatus::Partial;
    if (out.reason.empty())
      out.reason = "deadline reached before a complete plan; returning the best partial plan";
  } else {
    out.status = PlanStatus::NoPlan;
    out.reason = std::isfinite(incumbent_cost)
                     ? "no plan cheaper than the incumbent"
                     : "goal unreachable: every reachable stance (" + std::to_string(nodes.size()) +
                           ") was searched";
  }
  return out;
}

PlanResult FootstepPlanner::plan(const Stance& start_in) {
  const double t0 = clock_();
  expansions_this_call_ = 0;
  PlanResult out;
  const Stance start0 = snap(start_in);
  out.start = start0;
  if (!has_goal_) {
    out.reason = "no goal set";
    return out;
  }
  Stance start = start0;
  if (const std::string why = stand(start); !why.empty()) {
    out.reason = "start: " + why;
    return out;
  }
  settle_heuristic(start);
  if (!std::isfinite(h(start))) {
    out.reason = "goal unreachable: no walkable connection between start and goal in the map";
    out.time_s = clock_() - t0;
    return out;
  }
  double eps = options_.epsilon;
  PlanResult best;
  best.start = start;
  best.reason = "no plan";
  double incumbent = kInf;
  std::size_t expansions = 0;
  for (;;) {
    PlanResult r =
        search(StanceGoal{*this, !std::isfinite(incumbent)}, start, {}, incumbent, eps, t0);
    expansions += r.expansions;
    if (r.status == PlanStatus::Found) {
      incumbent = r.cost;
      best = r;
    } else if (best.status != PlanStatus::Found) {
      best = r;
    } else if (r.status == PlanStatus::NoPlan && !r.deadline_hit) {
      // This round found nothing cheaper than the incumbent: it is within this round's epsilon
      // (within 1, i.e. optimal, after the epsilon = 1 round).
      best.bound = std::min(best.bound, eps);
    }
    if (r.deadline_hit) best.deadline_hit = true;
    if (!options_.anytime || eps <= 1.0 || r.deadline_hit || r.status == PlanStatus::Partial ||
        best.bound <= 1.0)
      break;
    // The next round runs at no more than the bound already proven, which may be well inside
    // this round's epsilon (a round above it could prove nothing new). Stepping on down from there
    // rather than jumping to 1 keeps a round that can end inside the deadline: on the real map,
    // epsilon 3 proved 1.16 and a jump to 1 spent the rest of the 0.8 s without a plan.
    eps = std::max(1.0, std::min(eps - options_.epsilon_step, best.bound));
  }
  best.expansions = expansions;
  best.time_s = clock_() - t0;
  return best;
}

PlanResult FootstepPlanner::replan(const Stance& current_in, const PlanResult& previous) {
  const double t0 = clock_();
  expansions_this_call_ = 0;
  Stance current = snap(current_in);
  if (const std::string why = stand(current); !why.empty()) {
    PlanResult out;
    out.start = current;
    out.reason = "current stance: " + why;
    return out;
  }
  settle_heuristic(current);
  // Where along the previous plan the robot stands: the stance after step k.
  // The robot lands a little off the plan (a centimetre, a degree or two) and then snaps to the
  // lattice, which a moved goal may have moved (with the free-space table it lies in the goal's
  // frame): the planned pose snapped to the old lattice and the real one to the new may then lie
  // a cell diagonal and a heading bin apart, and it is still the planned node. Matching decides
  // only where reuse starts; every reused step is checked again from the real stance.
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const double same_xy = std::max(0.02, q * M_SQRT2 + 0.01);
  const double same_theta = std::max(0.09, bin + 0.03);
  auto same = [&](const FootPose& a, const FootPose& b) {
    return std::hypot(a.x - b.x, a.y - b.y) < same_xy &&
           std::abs(wrap_angle(a.theta - b.theta)) < same_theta;
  };
  std::size_t k = previous.steps.size() + 1;
  {
    Stance s = previous.start;
    if (s.support == current.support && same(s.left, current.left) && same(s.right, current.right))
      k = 0;
    for (std::size_t i = 0; i < previous.steps.size() && k > previous.steps.size(); ++i) {
      take_step(s, previous.steps[i]);
      if (s.support == current.support && same(s.left, current.left) &&
          same(s.right, current.right))
        k = i + 1;
    }
  }
  if (k > previous.steps.size()) return plan(current_in);

  // The still-valid prefix of what remains, walked from the current stance.
  std::vector<std::pair<Stance, double>> prefix;
  Stance s = current;
  double g = 0;
  for (std::size_t i = k; i < previous.steps.size(); ++i) {
    double cost = 0;
    if (!step_valid(s, previous.steps[i], &cost)) break;
    s.support = previous.steps[i].foot;
    s.foot(s.support) = previous.steps[i].pose;
    s.z(s.support) = foothold(previous.steps[i].pose).z;
    g += cost;
    prefix.push_back({s, g});
  }
  const bool complete = prefix.size() == previous.steps.size() - k &&
                        (prefix.empty() ? at_goal(current) : at_goal(s));

  if (complete) {
    // The rest of the previous plan is still valid and still reaches the goal.
    PlanResult out;
    out.status = PlanStatus::Found;
    out.start = current;
    for (std::size_t i = k; i < previous.steps.size(); ++i) out.steps.push_back(previous.steps[i]);
    for (std::size_t i = 0; i < out.steps.size(); ++i)
      out.steps[i].z = prefix[i].first.z(out.steps[i].foot);
    out.cost = g;
    out.reused = true;
    out.reused_steps = prefix.size();
    return keep_or_improve(std::move(out), current, prefix, t0);
  }
  // Part of the plan is blocked: first try to step around the blockage back onto the plan's
  // still-valid tail (a short search), and keep that when it is provably within reuse_epsilon
  // of optimal, or when a full search finds nothing better.
  const std::size_t blocked = k + prefix.size();
  std::size_t repair_spent = 0;  // expansions of a repair that found no way back
  if (blocked < previous.steps.size() && options_.repair_expansions > 0) {
    PlanResult around = rejoin(current, previous, blocked, prefix, t0);
    if (around.status == PlanStatus::Found)
      return keep_or_improve(std::move(around), current, prefix, t0);
    repair_spent = around.expansions;
  }
  // The goal moved, or there is no short way back onto the plan: search from the current stance,
  // seeded with the valid prefix so the search can continue from its end.
  PlanResult r = search(StanceGoal{*this}, current, prefix, kInf, options_.epsilon, t0);
  if (r.status == PlanStatus::NoPlan && !std::isfinite(h(current))) {
    r.reason = "goal unreachable: no walkable connection between start and goal in the map";
  }
  r.reused_steps = prefix.size();
  r.expansions += repair_spent;
  r.time_s = clock_() - t0;
  return r;
}

PlanResult FootstepPlanner::keep_or_improve(PlanResult kept, const Stance& current,
                                            const std::vector<std::pair<Stance, double>>& prefix,
                                            double t0) const {
  const double lower = h(current);  // bounds the optimal cost from below
  kept.bound = lower > 0 ? kept.cost / lower : (kept.cost == 0 ? 1.0 : kInf);
  if (kept.bound > options_.reuse_epsilon) {
    PlanResult better = search(StanceGoal{*this}, current, prefix, kept.cost, options_.epsilon, t0);
    better.expansions += kept.expansions;
    if (better.status == PlanStatus::Found) {
      better.reused_steps = prefix.size();
      better.time_s = clock_() - t0;
      return better;
    }
    // Nothing cheaper: the kept plan is within this search's epsilon, if it ran to the end.
    if (!better.deadline_hit) kept.bound = std::min(kept.bound, options_.epsilon);
    kept.expansions = better.expansions;
    kept.deadline_hit = better.deadline_hit;
  }
  kept.time_s = clock_() - t0;
  return kept;
}

PlanResult FootstepPlanner::rejoin(const Stance& current, const PlanResult& previous,
                                   std::size_t blocked,
                                   const std::vector<std::pair<Stance, double>>& prefix,
                                   double t0) const {
  PlanResult none;
  none.start = current;
  const std::vector<Footstep>& steps = previous.steps;
  const std::size_t n = steps.size();
  if (blocked >= n) return none;
  // The tail is worth rejoining only if it still ends at the goal.
  if (!at_goal(stance_after(previous.start, steps))) return none;
  // The previous plan's stances from the blocked step on, on the current map: whether each step
  // after the blocked one is still valid from the stance before it, and its cost.
  std::vector<char> valid(n, 0), lands(n, 0), stands(n, 0);
  std::vector<double> cost(n, 0);
  std::vector<Footstep> refreshed(steps.begin(), steps.end());
  Stance s = prefix.empty() ? current : prefix.back().first;
  for (std::size_t i = blocked; i < n; ++i) {
    const Foothold fh = foothold(steps[i].pose);
    refreshed[i].z = fh.ok ? fh.z : 0.0;
    if (i > blocked) valid[i] = step_valid(s, refreshed[i], &cost[i]);
    // Both feet of the stance after step i stand: this one, and the one placed before it (before
    // the blocked step, a foot of the valid prefix).
    lands[i] = fh.ok;
    stands[i] = fh.ok && (i == blocked || lands[i - 1]);
    take_step(s, refreshed[i]);
  }
  // Targets: the first few stances from which the whole rest of the plan is valid, nearest the
  // blockage first (the detour is shortest there).
  constexpr std::size_t kTargets = 6;
  std::vector<char> tail_valid(n, 0);
  tail_valid[n - 1] = 1;
  for (std::size_t i = n - 1; i-- > blocked;) tail_valid[i] = tail_valid[i + 1] && valid[i + 1];
  std::size_t first = n;
  for (std::size_t m = blocked; m + 1 < n; ++m) {
    if (tail_valid[m] && stands[m]) {
      first = m;
      break;
    }
  }
  // A short tail is not worth it: stepping back onto a stance a few steps from the goal is a
  // search as hard as reaching the goal itself. Five steps is where a tail pays on the lab
  // sweeps (docs/PERFORMANCE.md has the tails of three to seven).
  constexpr std::size_t kMinTail = 5;
  if (first == n || n - first < kMinTail) return none;
  RejoinGoal goal{
      *this, {refreshed.begin() + static_cast<std::ptrdiff_t>(first), refreshed.end()}, {}};
  std::vector<double> rest_from(n + 1, 0);  // the cost of steps i .. n - 1
  for (std::size_t i = n; i-- > first;) rest_from[i] = rest_from[i + 1] + cost[i];
  for (std::size_t m = first; m + 1 < n && goal.targets.size() < kTargets; ++m) {
    if (!tail_valid[m] || !stands[m]) continue;
    const std::size_t checked = std::min<std::size_t>(2, n - (m + 1));
    const FootPose& onto = steps[m + 1].pose;
    goal.targets.push_back({steps[m].foot, onto, m + 1 - first, checked, rest_from[m + 1 + checked],
                            field_.value_at(onto.x, onto.y)});
  }
  {
    const double q = options_.lattice_xy;
    goal.envelope_radius =
        std::hypot(std::max(std::abs(envelope_.lo.dx), std::abs(envelope_.hi.dx)) + q,
                   std::max(std::abs(envelope_.lo.dy), std::abs(envelope_.hi.dy)) + q) +
        1e-9;
  }
  // A detour is a few steps: options_.repair_expansions at most, or it is no repair (what a
  // failed repair spent is added to the full search's count). It is greedy, epsilon 3 at least:
  // its plan is kept only when replan() proves it within reuse_epsilon of optimal, so its own
  // bound does not matter, and at the planner's epsilon it took many times the expansions.
  constexpr double kRepairEpsilon = 3.0;
  PlanResult r = search(goal, current, prefix, kInf, std::max(kRepairEpsilon, options_.epsilon), t0,
                        options_.repair_expansions);
  if (r.status != PlanStatus::Found) {
    none.expansions = r.expansions;
    return none;
  }
  // What of the previous plan the repaired one kept: the prefix it went on from and the tail it
  // rejoined.
  r.reused = true;
  auto same = [&](const Footstep& a, const Footstep& b) {
    return a.foot == b.foot && lattice_key(a.pose) == lattice_key(b.pose);
  };
  const std::size_t k = blocked - prefix.size();
  std::size_t front = 0, back = 0;
  while (front < r.steps.size() && front < prefix.size() && same(r.steps[front], steps[k + front]))
    ++front;
  while (back + front < r.steps.size() && back < n - first &&
         same(r.steps[r.steps.size() - 1 - back], steps[n - 1 - back]))
    ++back;
  r.reused_steps = front + back;
  return r;
}

Result<Footstep> FootstepPlanner::joystick_step(const Stance& current_in, double forward,
                                                double left, double turn) const {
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
