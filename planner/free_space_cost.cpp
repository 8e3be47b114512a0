#include "stepmap/planner/free_space_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

#include "stepmap/planner/geometry.h"

namespace stepmap::planner {

namespace {

// One library step from a lattice state of the left foot at heading bin b: where the right foot
// lands, in cells and bins from that state, and what the step costs (in table units, rounded
// down).
struct Offset {
  std::int32_t b;       // the heading bin stepped from
  std::int32_t di, dj;  // the landing's cells from the support sole
  std::int32_t db;      // the landing's bins from the support's
  std::uint32_t cost;
};

// The rounding of the planner's snap (half away from zero), and both neighbours when `v` is so
// near a half that the planner's own arithmetic, done in the world frame, may round either way.
int roundings(double v, long out[2]) {
  out[0] = std::lround(v);
  const double frac = v - std::floor(v);
  if (std::abs(frac - 0.5) < 1e-6) {
    out[1] = out[0] == static_cast<long>(std::floor(v)) ? out[0] + 1 : out[0] - 1;
    return 2;
  }
  return 1;
}

// The planner's steps from every heading bin of a lattice in the goal frame, as it computes them:
// the landing rounded to the lattice, its cost from the rounded poses (the turn and the width
// measured against the support sole, as FootstepPlanner::step_valid does), for left support.
std::vector<Offset> lattice_offsets(const RobotModel& robot, const StepCosts& costs, double q,
                                    std::uint32_t heading_bins) {
  std::vector<Offset> offsets;
  const double bin = 2 * std::numbers::pi / heading_bins;
  const long bins = heading_bins;
  for (long b = 0; b < bins; ++b) {
    const double theta = std::remainder(b * bin, 2 * std::numbers::pi);
    const double c = std::cos(theta), s = std::sin(theta);
    for (const StepDelta& d : robot.steps) {
      long ri[2], rj[2], rb[2];
      const int ni = roundings((c * d.dx - s * d.dy) / q, ri);
      const int nj = roundings((s * d.dx + c * d.dy) / q, rj);
      const int nb = roundings(d.dtheta / bin, rb);
      for (int a = 0; a < ni; ++a) {
        for (int e = 0; e < nj; ++e) {
          for (int f = 0; f < nb; ++f) {
            // A landing sole over the support sole is no step (the planner's test, on soles a
            // hair smaller, so that rounding cannot drop a step the planner takes).
            const FootPose support{0, 0, theta};
            const FootPose landing{ri[a] * q, rj[e] * q, theta + rb[f] * bin};
            const double l = robot.foot_length - 2e-6, wd = robot.foot_width - 2e-6;
            if (polygons_overlap(foot_corners(landing, l, wd), foot_corners(support, l, wd)))
              continue;
            const double lateral = -s * (ri[a] * q) + c * (rj[e] * q);
            const double turn = std::abs(std::remainder(rb[f] * bin, 2 * std::numbers::pi));
            const double cost = costs.step_cost + costs.turn_cost * turn +
                                costs.side_cost * std::abs(std::abs(lateral) - robot.stance_width);
            const auto units =
                static_cast<std::uint32_t>(std::floor(cost * FreeSpaceCost::kUnits - 1e-6));
            offsets.push_back({static_cast<std::int32_t>(b), static_cast<std::int32_t>(ri[a]),
                               static_cast<std::int32_t>(rj[e]), static_cast<std::int32_t>(rb[f]),
                               units});
          }
        }
      }
    }
  }
  return offsets;
}

}  // namespace

StepReach FreeSpaceCost::lattice_reach(const RobotModel& robot, double lattice_xy,
                                       std::uint32_t heading_bins) {
  const std::vector<Offset> offsets = lattice_offsets(robot, StepCosts{}, lattice_xy, heading_bins);
  StepReach r;
  const double bin = 2 * std::numbers::pi / heading_bins;
  for (const Offset& a : offsets) {
    r.one = std::max(r.one, std::hypot(a.di, a.dj) * lattice_xy);
    double sx = 0, sy = 0, lx = 0, ly = 0;  // the support's and the landing's virtual midpoints
    virtual_midpoint(Foot::Left, {0, 0, a.b * bin}, robot.stance_width, sx, sy);
    virtual_midpoint(Foot::Right, {a.di * lattice_xy, a.dj * lattice_xy, (a.b + a.db) * bin},
                     robot.stance_width, lx, ly);
    r.mid = std::max(r.mid, std::hypot(lx - sx, ly - sy));
    r.turn = std::max(r.turn, std::abs(a.db) * bin);
  }
  // A hair more, for the planner's arithmetic in the world frame.
  r.one += 1e-9;
  r.turn += 1e-9;
  r.mid += 1e-9;
  return r;
}

int FreeSpaceCost::row_shift(double stance_width, double lattice_xy) {
  return static_cast<int>(std::lround(stance_width / lattice_xy) % 2);
}

double FreeSpaceCost::goal_sole_y(double stance_width, double lattice_xy) {
  return 0.5 * static_cast<double>(std::lround(stance_width / lattice_xy)) * lattice_xy;
}

FreeSpaceCost FreeSpaceCost::build(const RobotModel& robot, const StepCosts& costs,
                                   double lattice_xy, std::uint32_t heading_bins, double range,
                                   std::size_t max_cells) {
  FreeSpaceCost t;
  const StepReach reach = lattice_reach(robot, lattice_xy, heading_bins);
  const double q = lattice_xy, bin = 2 * std::numbers::pi / heading_bins;
  const long bins = heading_bins;
  t.bins_ = heading_bins;
  t.shift_ = row_shift(robot.stance_width, q);
  const long m = t.shift_;
  const double cells_per_side = std::sqrt(double(max_cells) / heading_bins);
  t.half_ = static_cast<int>(
      std::max(1.0, std::min(std::ceil(range / q), std::floor((cells_per_side - 1) / 2))));
  t.side_ = 2 * static_cast<std::uint32_t>(t.half_) + 1;
  const std::size_t plane = std::size_t(t.side_) * t.side_;
  const std::size_t n = plane * heading_bins;
  const int half = t.half_;

  const std::vector<Offset> offsets = lattice_offsets(robot, costs, q, heading_bins);
  // The right foot landing at (i + di, j + dj, b + db) is, mirrored, the left foot at
  // (i + di, -(j + dj) - m, -(b + db)): the table state it leads to. Backward, a table state
  // (i', j', b') is reached from (i' - di, -j' - dj - m, b) by each offset whose mirrored landing
  // bin is b'.
  auto wrap_bin = [&](long b) {
    return ((b % bins) + bins) % bins;
  };
  std::vector<std::vector<Offset>> from(heading_bins);
  for (const Offset& o : offsets) from[std::size_t(o.b)].push_back(o);
  // [j][i][b]: a cell's headings share cache lines (a state's predecessors are near it in the
  // plane but spread over the headings).
  auto index = [&](long b, long i, long j) {
    return (std::size_t(j + half) * t.side_ + std::size_t(i + half)) * heading_bins +
           std::size_t(b);
  };
  auto inside = [&](long i, long j) {
    return i >= -half && i <= half && j >= -half && j <= half;
  };

  // Dial's algorithm over integer costs: one bucket per cost value. (Expanding wider buckets in
  // memory order, for locality, was slower: the sort cost more than the loads it saved.)
  t.cost_.assign(n, kSaturated);
  std::vector<std::vector<std::uint32_t>> buckets(std::size_t(kSaturated) + 1);
  auto offer = [&](std::size_t c, std::uint32_t units) {
    if (units >= kSaturated || units >= t.cost_[c]) return;
    t.cost_[c] = static_cast<std::uint16_t>(units);
    buckets[units].push_back(static_cast<std::uint32_t>(c));
  };
  // The goal region: the left sole within tolerance of its goal pose (the closing step is free).
  // A hair wider than the planner's test, so that rounding cannot shrink it.
  const double gy = goal_sole_y(robot.stance_width, q);
  const long gj = std::lround(gy / q - 0.5 * m);  // the left goal sole's row
  const double tol_xy = costs.goal_tolerance_xy + 1e-6,
               tol_theta = costs.goal_tolerance_theta + 1e-6;
  for (long b = 0; b < bins; ++b) {
    if (std::abs(std::remainder(b * bin, 2 * std::numbers::pi)) > tol_theta) continue;
    const long r = static_cast<long>(std::ceil(tol_xy / q));
    for (long j = gj - r; j <= gj + r; ++j) {
      for (long i = -r; i <= r; ++i) {
        if (inside(i, j) && std::hypot(i * q, (j - gj) * q) <= tol_xy) offer(index(b, i, j), 0);
      }
    }
  }
  // The pair closing (FootstepPlanner::can_close): from a left sole that the right goal sole
  // (0, -gy, 0) lies within a library step's reach and bounding box of, the right foot steps
  // exactly onto it and the left foot then onto its own goal pose, a step of at least step_cost:
  // seeded at that least cost of the pair (the goal entry's f is g plus the pair's cost), rounded
  // down, over a hair more than the planner tests (which also tests the midpoint's reach and the
  // soles' overlap: a superset keeps the table a lower bound).
  {
    const StepBox box = step_library_box(robot);
    const double slack = 1e-6;
    const long r = static_cast<long>(std::ceil(reach.one / q)) + 1;
    const long mid_row = std::lround(-gy / q - 0.5 * m);
    for (long b = 0; b < bins; ++b) {
      const double theta = std::remainder(b * bin, 2 * std::numbers::pi);
      if (std::abs(theta) > reach.turn + slack) continue;
      const double c = std::cos(theta), sn = std::sin(theta);
      for (long j = mid_row - r; j <= mid_row + r; ++j) {
        for (long i = -r; i <= r; ++i) {
          if (!inside(i, j)) continue;
          const double wx = -i * q, wy = -gy - (j + 0.5 * m) * q;  // to the goal sole
          if (std::hypot(wx, wy) > reach.one + slack) continue;
          const double dx = c * wx + sn * wy, dy = -sn * wx + c * wy, dt = -theta;
          if (!box.contains(dx, dy, dt, q + slack, bin + slack)) continue;
          const double cost = 2 * costs.step_cost + costs.turn_cost * std::abs(theta) +
                              costs.side_cost * std::abs(std::abs(dy) - robot.stance_width);
          offer(index(b, i, j), static_cast<std::uint32_t>(std::floor(cost * kUnits - 1e-6)));
        }
      }
    }
  }
  // A path that leaves the table: from its first state outside, at least the steps that the
  // straight distance to the nearer goal sole and the heading still to turn take (the planner's
  // own bound outside the table), so that the table stays a lower bound near its edge.
  auto outside_bound = [&](long i, long j, long b) {
    const FootPose sole{i * q, (j + 0.5 * m) * q, std::remainder(b * bin, 2 * std::numbers::pi)};
    const double d = std::min(std::hypot(sole.x, sole.y - gy), std::hypot(sole.x, sole.y + gy));
    double mx = 0, my = 0;  // the goal stance's virtual midpoints are both at the origin
    virtual_midpoint(Foot::Left, sole, robot.stance_width, mx, my);
    return steps_lower_bound(d, std::hypot(mx, my), std::abs(sole.theta), costs, reach,
                             robot.stance_width);
  };
  {
    int band = 0;
    for (const Offset& o : offsets) band = std::max({band, std::abs(o.di), std::abs(o.dj)});
    for (long b = 0; b < bins; ++b) {
      for (long j = -half; j <= half; ++j) {
        for (long i = -half; i <= half; ++i) {
          if (i > -half + band && i < half - band && j > -half + band && j < half - band)
            i = half - band;  // the band's interior: every landing stays in the table
          for (const Offset& o : from[std::size_t(b)]) {
            const long li = i + o.di, lj = -(j + o.dj) - m;  // the landing, mirrored
            if (inside(li, lj)) continue;
            const double lb = outside_bound(li, lj, wrap_bin(-(b + o.db)));
            offer(index(b, i, j),
                  o.cost + static_cast<std::uint32_t>(std::floor(lb * kUnits - 1e-6)));
          }
        }
      }
    }
  }
  // Each backward edge as one index delta: the predecessor of the state at (i2, j2) is at
  // (i2 - di, -j2 - dj - m), so its index is (i2 - j2 side) bins plus a constant of the edge.
  // Away from the edges of the table every predecessor is inside and goes unchecked.
  struct Back {
    std::int64_t delta;
    std::int32_t di, dj;
    std::uint32_t cost;
  };
  std::vector<std::vector<Back>> back(heading_bins);  // by the state's bin, -(b + db)
  int reach_cells = 0;
  for (const Offset& o : offsets) {
    const std::int64_t k =
        ((std::int64_t(-o.dj) - m + half) * t.side_ + (half - o.di)) * std::int64_t(heading_bins) +
        o.b;
    back[std::size_t(wrap_bin(-(o.b + o.db)))].push_back({k, o.di, o.dj, o.cost});
    reach_cells = std::max({reach_cells, std::abs(o.di), std::abs(o.dj) + 1});
  }
  const long safe = half - reach_cells;
  const std::int64_t row = std::int64_t(t.side_) * heading_bins;
  for (std::size_t bucket = 0; bucket < buckets.size(); ++bucket) {
    std::vector<std::uint32_t> cells;
    cells.swap(buckets[bucket]);  // freed as it is done: the frontier is what stays in memory
    const auto units = static_cast<std::uint32_t>(bucket);
    for (const std::uint32_t c : cells) {
      if (t.cost_[c] != units) continue;  // improved since it was queued
      const long b2 = static_cast<long>(c % heading_bins);
      const long cell = static_cast<long>(c / heading_bins);
      const long i2 = cell % t.side_ - half, j2 = cell / t.side_ - half;
      const std::int64_t base = std::int64_t(i2) * heading_bins - std::int64_t(j2) * row;
      const bool interior = std::abs(i2) <= safe && std::abs(j2) <= safe;
      for (const Back& e : back[std::size_t(b2)]) {
        if (!interior && !inside(i2 - e.di, -j2 - e.dj - m)) continue;
        const std::size_t p = static_cast<std::size_t>(base + e.delta);
        const std::uint32_t v = units + e.cost;
        if (v < t.cost_[p] && v < kSaturated) {
          t.cost_[p] = static_cast<std::uint16_t>(v);
          buckets[v].push_back(static_cast<std::uint32_t>(p));
        }
      }
    }
  }
  return t;
}

std::shared_ptr<const FreeSpaceCost> FreeSpaceCost::shared(const RobotModel& robot,
                                                           const StepCosts& costs,
                                                           double lattice_xy,
                                                           std::uint32_t heading_bins, double range,
                                                           std::size_t max_cells) {
  // Everything the table depends on, as numbers compared exactly.
  std::vector<double> key = {robot.foot_length,
                             robot.foot_width,
                             robot.stance_width,
                             costs.step_cost,
                             costs.turn_cost,
                             costs.side_cost,
                             costs.goal_tolerance_xy,
                             costs.goal_tolerance_theta,
                             lattice_xy,
                             double(heading_bins),
                             range,
                             double(max_cells)};
  for (const StepDelta& d : robot.steps) key.insert(key.end(), {d.dx, d.dy, d.dtheta});
  static std::mutex mutex;
  static std::vector<std::pair<std::vector<double>, std::weak_ptr<const FreeSpaceCost>>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  std::erase_if(cache, [](const auto& e) { return e.second.expired(); });
  for (const auto& [k, table] : cache) {
    if (k == key) return table.lock();
  }
  auto table = std::make_shared<const FreeSpaceCost>(
      build(robot, costs, lattice_xy, heading_bins, range, max_cells));
  cache.emplace_back(std::move(key), table);
  return table;
}

double mid_goal_tolerance(const StepCosts& costs, double stance_width) {
  // Within the goal tolerance the sole's virtual midpoint is within the tolerance plus the chord
  // the tolerated turn swings it through.
  return costs.goal_tolerance_xy + stance_width * std::sin(0.5 * costs.goal_tolerance_theta);
}

double steps_lower_bound(double sole_distance, double mid_distance, double turn,
                         const StepCosts& costs, const StepReach& reach, double stance_width) {
  return steps_lower_bound_within(sole_distance, mid_distance, turn, costs, reach,
                                  mid_goal_tolerance(costs, stance_width));
}

double steps_lower_bound_within(double sole_distance, double mid_distance, double turn,
                                const StepCosts& costs, const StepReach& reach,
                                double mid_tolerance) {
  // Each count is a 1-Lipschitz function of what a step changes by at most its reach, over that
  // reach: so each, and their max, is consistent.
  const double by_sole = std::max(0.0, sole_distance - costs.goal_tolerance_xy) / reach.one;
  const double by_mid = reach.mid > 0 ? std::max(0.0, mid_distance - mid_tolerance) / reach.mid : 0;
  const double by_heading =
      reach.turn > 0 ? std::max(0.0, turn - costs.goal_tolerance_theta) / reach.turn : 0.0;
  return costs.step_cost * std::max({by_sole, by_mid, by_heading});
}

}  // namespace stepmap::planner
