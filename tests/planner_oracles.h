#pragma once
// The planner tests' oracles, shared by their files: an independent validity check by point
// sampling (no code shared with the planner), an exhaustive Dijkstra over the planner's own
// graph, and the robots and planners the tests use.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "planner_maps.h"
#include "prng.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/planner.h"

namespace stepmap::planner_test {

using planner::Foot;
using planner::FootstepPlanner;
using planner::PlanResult;
using planner::PlanStatus;
using planner::Stance;

// --- An independent validity check: point sampling at 5 mm, no code shared with the planner ---

struct SampledMap {
  const OccupancyGrid* occ = nullptr;
  const HeightMap* hm = nullptr;
  bool flat = false;
  // +inf when unknown or outside; the occupancy grid wins for "may a sole be here".
  bool free_at(double x, double y) const {
    if (occ) {
      const GridSpec& g = occ->grid;
      const double fi = std::floor((x - g.x0) / g.resolution),
                   fj = std::floor((y - g.y0) / g.resolution);
      if (fi < 0 || fj < 0 || fi >= g.width || fj >= g.height) return false;
      const std::int8_t v = occ->at(std::uint32_t(fi), std::uint32_t(fj));
      if (v < 0 || v >= 50) return false;
    }
    return std::isfinite(height_at(x, y)) || !hm;
  }
  double height_at(double x, double y) const {
    if (hm) {
      const GridSpec& g = hm->grid;
      const double fi = std::floor((x - g.x0) / g.resolution),
                   fj = std::floor((y - g.y0) / g.resolution);
      if (fi < 0 || fj < 0 || fi >= g.width || fj >= g.height) return INFINITY;
      const float v = hm->at(std::uint32_t(fi), std::uint32_t(fj));
      if (std::isfinite(v)) return v;
    }
    if (occ) {
      const GridSpec& g = occ->grid;
      const double fi = std::floor((x - g.x0) / g.resolution),
                   fj = std::floor((y - g.y0) / g.resolution);
      if (fi < 0 || fj < 0 || fi >= g.width || fj >= g.height) return INFINITY;
      const std::int8_t v = occ->at(std::uint32_t(fi), std::uint32_t(fj));
      if (v >= 0 && v < 50) return 0.0;
      if (v >= 50 && flat) return 0.0;
    }
    return INFINITY;
  }
};

inline std::vector<std::pair<double, double>> sole_points(const planner::FootPose& f,
                                                          const RobotModel& r) {
  std::vector<std::pair<double, double>> pts;
  const double c = std::cos(f.theta), s = std::sin(f.theta);
  for (double a = -r.foot_length / 2 + 0.0025; a < r.foot_length / 2; a += 0.005) {
    for (double b = -r.foot_width / 2 + 0.0025; b < r.foot_width / 2; b += 0.005) {
      pts.push_back({f.x + c * a - s * b, f.y + s * a + c * b});
    }
  }
  return pts;
}

inline bool inside_sole(const planner::FootPose& f, const RobotModel& r, double x, double y) {
  const double c = std::cos(f.theta), s = std::sin(f.theta);
  const double a = c * (x - f.x) + s * (y - f.y), b = -s * (x - f.x) + c * (y - f.y);
  return std::abs(a) < r.foot_length / 2 - 1e-6 && std::abs(b) < r.foot_width / 2 - 1e-6;
}

// Returns "" when every step of the plan is valid, else what is wrong with which step.
inline std::string independent_check(const PlanResult& plan, const RobotModel& r,
                                     const SampledMap& m) {
  Stance s = plan.start;
  double reach = 0;
  for (const auto& d : r.steps) reach = std::max(reach, std::hypot(d.dx, d.dy));
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const auto& step = plan.steps[k];
    const std::string at = "step " + std::to_string(k) + ": ";
    if (step.foot == s.support) return at + "the support foot moved";
    const planner::FootPose& stand = s.foot(s.support);
    const planner::FootPose& lift = s.foot(step.foot);
    double hi = -INFINITY, lo = INFINITY;
    for (auto [x, y] : sole_points(step.pose, r)) {
      if (!m.free_at(x, y)) return at + "the sole is on an obstacle or unknown cell";
      if (inside_sole(stand, r, x, y)) return at + "the feet overlap";
      const double h = m.hm ? m.height_at(x, y) : 0.0;
      hi = std::max(hi, h);
      lo = std::min(lo, h);
    }
    if (hi - lo > r.max_foothold_spread + 1e-6) return at + "foothold not flat";
    const double z_stand = s.z(s.support);
    if (hi - z_stand > r.max_step_up + 1e-6 || z_stand - hi > r.max_step_down + 1e-6)
      return at + "step too high";
    if (std::hypot(step.pose.x - stand.x, step.pose.y - stand.y) > reach + 0.02)
      return at + "step longer than the library";
    // The swing: points along the straight path of the sole centre; the legs: the segment between
    // the two sole centres.
    const double top = std::max(s.z(step.foot), hi) + r.step_over_height + 1e-6;
    for (double t = 0; t <= 1.0; t += 0.02) {
      const double x = lift.x + t * (step.pose.x - lift.x), y = lift.y + t * (step.pose.y - lift.y);
      if (m.height_at(x, y) > top) return at + "the swing passes over something too high";
      const double lx = stand.x + t * (step.pose.x - stand.x),
                   ly = stand.y + t * (step.pose.y - stand.y);
      if (m.height_at(lx, ly) > std::max(z_stand, hi) + r.step_over_height + 1e-6)
        return at + "the legs straddle an obstacle";
    }
    s.support = step.foot;
    s.foot(step.foot) = step.pose;
    s.z(step.foot) = hi;
  }
  return "";
}

// --- The oracle: exhaustive uniform-cost search over the planner's own graph ---

inline double dijkstra_cost(const FootstepPlanner& p, const Stance& start_in) {
  auto start = p.lattice_stance(start_in);
  if (!start) return INFINITY;
  struct Key {
    long v[7];
    bool operator<(const Key& o) const {
      return std::lexicographical_compare(v, v + 7, o.v, o.v + 7);
    }
  };
  auto key = [&](const Stance& s) {
    auto q = [](double v) {
      return std::lround(v * 1000);
    };
    const auto& a = s.foot(s.support);
    const auto& b = s.foot(planner::other(s.support));
    return Key{{long(s.support), q(a.x), q(a.y), q(a.theta), q(b.x), q(b.y), q(b.theta)}};
  };
  std::map<Key, double> best;
  using E = std::pair<double, std::size_t>;
  std::vector<Stance> states = {*start};
  std::priority_queue<E, std::vector<E>, std::greater<E>> open;
  open.push({0.0, 0});
  best[key(*start)] = 0;
  while (!open.empty()) {
    auto [g, id] = open.top();
    open.pop();
    // A goal-test stance plus its closing step is queued as a finished plan (the sentinel id):
    // the first one popped is the cheapest whole plan.
    if (id == std::size_t(-1)) return g;
    const Stance s = states[id];
    if (g > best[key(s)]) continue;
    planner::Footstep closing[2];
    int closing_count = 0;
    double closing_cost = 0;
    if (p.goal_test(s, closing, closing_count, closing_cost))
      open.push({g + closing_cost, std::size_t(-1)});
    for (const auto& [next, c] : p.successors(s)) {
      const Key k = key(next);
      auto it = best.find(k);
      if (it == best.end() || g + c < it->second) {
        best[k] = g + c;
        states.push_back(next);
        open.push({g + c, states.size() - 1});
      }
    }
  }
  return INFINITY;
}

// Options the exhaustive oracle can match on small rooms: whole stances as states (the oracle
// searches them: compare like with like), a coarse lattice and loose goal tolerances.
inline planner::PlannerOptions oracle_options() {
  planner::PlannerOptions o;
  o.stance_states = true;
  o.lattice_xy = 0.02;
  o.heading_bins = 16;
  o.goal_tolerance_xy = 0.04;
  o.goal_tolerance_theta = 0.4;
  return o;
}

inline RobotModel nao() {
  return robot_preset("nao").value();
}
inline RobotModel hrp2() {
  return robot_preset("hrp2").value();
}

inline FootstepPlanner make_planner(RobotModel r, OccupancyGrid occ, planner::PlannerOptions o = {},
                                    std::optional<HeightMap> hm = std::nullopt, bool flat = false) {
  auto t = planner::Terrain::create(std::move(occ), std::move(hm), flat);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.message());
  auto p = FootstepPlanner::create(std::move(r), std::move(t.value()), o);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.message());
  return std::move(p.value());
}

}  // namespace stepmap::planner_test
