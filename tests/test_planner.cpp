#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <tuple>

#include "core/height_map.h"
#include "core/occupancy_grid.h"
#include "core/robot_model.h"
#include "planner/planner.h"
#include "planner_maps.h"
#include "prng.h"

namespace stepmap {
namespace {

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

std::vector<std::pair<double, double>> sole_points(const planner::FootPose& f,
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

bool inside_sole(const planner::FootPose& f, const RobotModel& r, double x, double y) {
  const double c = std::cos(f.theta), s = std::sin(f.theta);
  const double a = c * (x - f.x) + s * (y - f.y), b = -s * (x - f.x) + c * (y - f.y);
  return std::abs(a) < r.foot_length / 2 - 1e-6 && std::abs(b) < r.foot_width / 2 - 1e-6;
}

// Returns "" when every step of the plan is valid, else what is wrong with which step.
std::string independent_check(const PlanResult& plan, const RobotModel& r, const SampledMap& m) {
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

double dijkstra_cost(const FootstepPlanner& p, const Stance& start_in) {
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
planner::PlannerOptions oracle_options() {
  planner::PlannerOptions o;
  o.stance_states = true;
  o.lattice_xy = 0.02;
  o.heading_bins = 16;
  o.goal_tolerance_xy = 0.04;
  o.goal_tolerance_theta = 0.4;
  return o;
}

RobotModel nao() {
  return robot_preset("nao").value();
}
RobotModel hrp2() {
  return robot_preset("hrp2").value();
}

FootstepPlanner make_planner(RobotModel r, OccupancyGrid occ, planner::PlannerOptions o = {},
                             std::optional<HeightMap> hm = std::nullopt, bool flat = false) {
  auto t = planner::Terrain::create(std::move(occ), std::move(hm), flat);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.message());
  auto p = FootstepPlanner::create(std::move(r), std::move(t.value()), o);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.message());
  return std::move(p.value());
}

TEST(Robot, PresetsAndMirroring) {
  const RobotModel n = nao();
  EXPECT_EQ(n.steps.size(), 10u);  // paper 001's ten element steps
  EXPECT_TRUE(validate(n).ok());
  EXPECT_TRUE(validate(hrp2()).ok());
  EXPECT_FALSE(robot_preset("asimo").ok());
  // The same library step from left and right support lands mirrored.
  const planner::FootPose origin{0, 0, 0};
  const auto l = planner::apply_step(origin, Foot::Left, n.steps[7]);
  const auto r = planner::apply_step(origin, Foot::Right, n.steps[7]);
  EXPECT_NEAR(l.x, r.x, 1e-12);
  EXPECT_NEAR(l.y, -r.y, 1e-12);
  EXPECT_NEAR(l.theta, -r.theta, 1e-12);
  EXPECT_LT(l.y, 0);  // left support: the right foot lands on the right
}

// Every step of each preset's library is a valid step on an empty floor from the nominal stance,
// for both support feet: a library step whose landing sole overlaps the support sole can never
// be taken (the NAO's turns once did, and the robot could not turn at all).
TEST(Robot, EveryLibraryStepIsTakeableOnAnEmptyFloor) {
  for (const RobotModel& robot : {nao(), hrp2()}) {
    const GridSpec g{-1, -1, 0.02, 100, 100};
    FootstepPlanner p = make_planner(robot, OccupancyGrid::filled(g, kOccFree));
    for (const Foot support : {Foot::Left, Foot::Right}) {
      const planner::Stance from = planner::stance_at(0, 0, 0.3, support, robot.stance_width);
      for (std::size_t k = 0; k < robot.steps.size(); ++k) {
        const planner::Footstep to{
            other(support), planner::apply_step(from.foot(support), support, robot.steps[k]), 0};
        EXPECT_TRUE(p.step_valid(from, to))
            << robot.name << " step " << k << " from " << planner::to_string(support) << " support";
      }
    }
  }
}

// wrap_angle takes shortcuts (the search calls it for every state); it must return what
// std::remainder(a, 2 pi) does, bit for bit, in range, one turn off, and farther.
TEST(Geometry, WrapAngleIsTheRemainder) {
  test::Prng rng(3);
  for (int k = 0; k < 20000; ++k) {
    const double a = k < 10000 ? rng.uniform(-3 * M_PI, 3 * M_PI) : rng.uniform(-40.0, 40.0);
    ASSERT_EQ(planner::wrap_angle(a), std::remainder(a, 2 * M_PI)) << a;
  }
  for (const double a : {M_PI, -M_PI, 3 * M_PI, -3 * M_PI, std::nextafter(M_PI, 4.0),
                         std::nextafter(-M_PI, -4.0), std::nextafter(3 * M_PI, 0.0)}) {
    EXPECT_EQ(std::abs(planner::wrap_angle(a)), std::abs(std::remainder(a, 2 * M_PI))) << a;
  }
}

// The coverage takes a row's cells from the polygon's x-extent in the row; the separating-axis
// test (ConvexShape) is the oracle, cell by cell over the polygon's bounding box: soles at random
// poses, and on a lattice aligned with the grid, where their edges lie on cell boundaries and
// corners on cell corners (touching is not covering), and swing hulls of eight vertices.
TEST(Geometry, CoverageEqualsTheSeparatingAxisTest) {
  test::Prng rng(17);
  const GridSpec g{0, 0, 0.01, 120, 120};
  auto check = [&](std::span<const planner::Vec2> poly) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> covered;
    planner::for_each_covered_cell(g, poly, [&](std::uint32_t i, std::uint32_t j) {
      covered.insert({i, j});
      return true;
    });
    const planner::ConvexShape shape(poly);
    int expected = 0;
    for (std::uint32_t j = 0; j < g.height; ++j) {
      for (std::uint32_t i = 0; i < g.width; ++i) {
        const double x0 = i * g.resolution, y0 = j * g.resolution;
        const bool overlap = shape.overlaps_box(x0, y0, x0 + g.resolution, y0 + g.resolution);
        expected += overlap;
        ASSERT_EQ(covered.count({i, j}) == 1, overlap) << "cell " << i << ", " << j;
      }
    }
    ASSERT_EQ(static_cast<int>(covered.size()), expected);
  };
  for (int n = 0; n < 300; ++n) {
    planner::FootPose f{rng.uniform(0.3, 0.9), rng.uniform(0.3, 0.9), rng.uniform(-M_PI, M_PI)};
    if (n % 3 == 0) {  // on a 2 cm lattice at a multiple of 90 degrees: edges on cell boundaries
      f = {0.02 * std::round(f.x / 0.02), 0.02 * std::round(f.y / 0.02),
           M_PI_2 * std::round(f.theta / M_PI_2)};
    }
    const auto sole = planner::foot_corners(f, 0.24, 0.14);
    SCOPED_TRACE("sole at " + std::to_string(f.x) + ", " + std::to_string(f.y) + ", " +
                 std::to_string(f.theta));
    check(sole);
    // A swing: this sole and another up to 30 cm away, their convex hull.
    const planner::FootPose to{f.x + rng.uniform(-0.3, 0.3), f.y + rng.uniform(-0.3, 0.3),
                               f.theta + rng.uniform(-0.5, 0.5)};
    const auto other = planner::foot_corners(to, 0.24, 0.14);
    std::array<planner::Vec2, 8> points;
    std::array<planner::Vec2, 16> scratch;
    std::copy(sole.begin(), sole.end(), points.begin());
    std::copy(other.begin(), other.end(), points.begin() + 4);
    check(planner::convex_hull(std::span(points), std::span(scratch)));
  }
}

TEST(Geometry, CoverageAgreesWithDenseSampling) {
  test::Prng rng(7);
  const GridSpec g{0, 0, 0.02, 60, 60};
  for (int n = 0; n < 200; ++n) {
    const planner::FootPose f{rng.uniform(0.3, 0.9), rng.uniform(0.3, 0.9),
                              rng.uniform(-M_PI, M_PI)};
    const auto c = planner::foot_corners(f, 0.16, 0.088);
    std::set<std::pair<std::uint32_t, std::uint32_t>> covered, sampled;
    planner::for_each_covered_cell(g, {c.begin(), c.end()}, [&](std::uint32_t i, std::uint32_t j) {
      covered.insert({i, j});
      return true;
    });
    for (auto [x, y] : sole_points(f, RobotModel{"", 0.16, 0.088, 0.1, 0, 0, 0, 0, 1, {}, {}})) {
      sampled.insert({std::uint32_t(x / 0.02), std::uint32_t(y / 0.02)});
    }
    for (const auto& cell : sampled)
      EXPECT_TRUE(covered.count(cell)) << "a sampled cell is not covered";
    // Every covered cell really meets the rectangle: its square and the foot overlap.
    for (const auto& [i, j] : covered) {
      const std::vector<planner::Vec2> sq = {{i * 0.02, j * 0.02},
                                             {(i + 1) * 0.02, j * 0.02},
                                             {(i + 1) * 0.02, (j + 1) * 0.02},
                                             {i * 0.02, (j + 1) * 0.02}};
      EXPECT_TRUE(planner::polygons_overlap({c.begin(), c.end()}, sq));
    }
  }
}

// Optimality: on small maps built to force a detour, A* with epsilon = 1 finds the cost of an
// exhaustive uniform-cost search over the same lattice. On a 2 cm map and on a 1 cm one, where
// the distance field's cells are 2 x 2 of the map's (the lattice's spacing).
TEST(Planner, OptimalAgainstExhaustiveDijkstra) {
  planner::PlannerOptions o = oracle_options();
  struct Case {
    double wall_y0, wall_y1;
    double gx, gy;
  };
  // A wall from below, a wall from above, and no wall with a turn at the goal.
  for (const double res : {0.02, 0.01}) {
    for (const Case& c :
         {Case{0.0, 0.45, 0.75, 0.3}, Case{0.3, 0.8, 0.7, 0.25}, Case{0.0, 0.0, 0.55, 0.5}}) {
      SCOPED_TRACE("map cell " + std::to_string(res) + ", goal " + std::to_string(c.gx));
      OccupancyGrid occ = test::free_room(0.9, 0.8, res);
      if (c.wall_y1 > 0)
        test::mark(occ, 0.38, c.wall_y0, 0.44, c.wall_y1, kOccOccupied);  // a wall to go around
      FootstepPlanner p = make_planner(nao(), occ, o);
      ASSERT_TRUE(p.set_goal(planner::stance_at(c.gx, c.gy, 0, Foot::Left, 0.1)).ok());
      const Stance start = planner::stance_at(0.12, 0.3, 0, Foot::Left, 0.1);
      const PlanResult r = p.plan(start);
      ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
      const double oracle = dijkstra_cost(p, start);
      EXPECT_NEAR(r.cost, oracle, 1e-9) << "planner " << r.cost << " vs exhaustive " << oracle;
      EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
      // Weighted A* respects its bound.
      p.mutable_options().epsilon = 2.0;
      const PlanResult w = p.plan(start);
      ASSERT_EQ(w.status, PlanStatus::Found);
      EXPECT_LE(w.cost, 2.0 * oracle + 1e-9);
      EXPECT_LE(w.cost, w.bound * oracle + 1e-9) << "the proven bound";
      EXPECT_LE(w.expansions, r.expansions);
    }
  }
}

// Anytime: from epsilon 3 down to 1 while time remains, each round pruned by the plan before and
// started below the bound already proven. Run out, it ends optimal (against the exhaustive
// search); stopped after its first round, it keeps that round's plan with the bound proven.
TEST(Planner, AnytimeEndsOptimalAndKeepsItsPlanWhenStopped) {
  OccupancyGrid occ = test::free_room(0.9, 0.8, 0.02);
  test::mark(occ, 0.38, 0.0, 0.44, 0.45, kOccOccupied);
  planner::PlannerOptions o = oracle_options();
  o.epsilon = 3.0;
  FootstepPlanner single = make_planner(nao(), occ, o);
  o.anytime = true;
  FootstepPlanner anytime = make_planner(nao(), occ, o);
  const Stance goal = planner::stance_at(0.75, 0.3, 0, Foot::Left, 0.1);
  ASSERT_TRUE(single.set_goal(goal).ok());
  ASSERT_TRUE(anytime.set_goal(goal).ok());
  const Stance start = planner::stance_at(0.12, 0.3, 0, Foot::Left, 0.1);
  const double oracle = dijkstra_cost(anytime, start);
  const PlanResult first = single.plan(start);
  ASSERT_EQ(first.status, PlanStatus::Found) << first.reason;
  const PlanResult r = anytime.plan(start);
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_EQ(r.bound, 1.0);
  EXPECT_NEAR(r.cost, oracle, 1e-9);
  EXPECT_GT(r.expansions, first.expansions) << "it went on after the first round";
  EXPECT_EQ(independent_check(r, anytime.robot(), {&occ, nullptr, false}), "");
  // Stopped by an expansion budget just past the first round: that round's plan and bound.
  anytime.mutable_options().max_expansions = first.expansions + 1;
  const PlanResult stopped = anytime.plan(start);
  ASSERT_EQ(stopped.status, PlanStatus::Found) << stopped.reason;
  EXPECT_TRUE(stopped.deadline_hit);
  EXPECT_NEAR(stopped.cost, first.cost, 1e-9);
  EXPECT_EQ(stopped.bound, first.bound);
  EXPECT_LE(stopped.cost, stopped.bound * oracle + 1e-9);
}

// The bound a weighted search reports is the tighter of epsilon and what it proves (the cost over
// the least g + h left on OPEN, among the improvements it dropped, or the incumbent: planner.cpp,
// after ARA*). Against the exhaustive search, from random starts round a wall, it must hold, and
// it must be inside epsilon somewhere, or it proves nothing epsilon did not.
TEST(Planner, ProvenBoundHoldsAgainstTheExhaustiveSearch) {
  OccupancyGrid occ = test::free_room(0.9, 0.8, 0.02);
  test::mark(occ, 0.38, 0.0, 0.44, 0.45, kOccOccupied);
  planner::PlannerOptions o = oracle_options();
  test::Prng rng(test::test_seeds({21}).front());
  int found = 0, tighter = 0;
  for (const double epsilon : {1.5, 2.0, 3.0}) {
    o.epsilon = epsilon;
    FootstepPlanner p = make_planner(nao(), occ, o);
    ASSERT_TRUE(p.set_goal(planner::stance_at(0.75, 0.3, 0, Foot::Left, 0.1)).ok());
    for (int k = 0; k < 4; ++k) {
      const Stance start = planner::stance_at(rng.uniform(0.1, 0.3), rng.uniform(0.15, 0.65),
                                              rng.uniform(-1.0, 1.0), Foot::Left, 0.1);
      const PlanResult r = p.plan(start);
      if (r.status != PlanStatus::Found) continue;  // a start on or too near the wall
      ++found;
      const double oracle = dijkstra_cost(p, start);
      SCOPED_TRACE("epsilon " + std::to_string(epsilon) + ", start " + std::to_string(k));
      EXPECT_GE(r.bound, 1.0);
      EXPECT_LE(r.bound, epsilon);
      EXPECT_LE(r.cost, r.bound * oracle + 1e-9) << "cost " << r.cost << ", optimal " << oracle;
      tighter += r.bound < epsilon - 1e-9;
    }
  }
  EXPECT_GE(found, 8);
  EXPECT_GE(tighter, found / 2) << "the proven bound is inside epsilon in most searches";
}

// The early stop (stop_once_proven): weighted A* ends once its cheapest plan is proven within
// epsilon, not once no state has a smaller g + epsilon h. On the lab room across its boxes, at
// epsilon 1.5 and 3, with and without the stop: every plan is valid with its proven bound within
// epsilon (ProvenBoundHoldsAgainstTheExhaustiveSearch checks such bounds against the optimum), and
// the stop spends at most a third of the classic search's expansions (measured: 285 against
// 3 653 at epsilon 3, 557 against 7 715 at 1.5).
TEST(Planner, WeightedSearchStopsOnceItsPlanIsProvenWithinEpsilon) {
  const OccupancyGrid lab = test::lab_room();
  const Stance goal = planner::stance_at(3.5, 3.5, M_PI / 4, Foot::Left, 0.19);
  const Stance start = planner::stance_at(0.5, 0.5, M_PI / 4, Foot::Left, 0.19);
  for (const double epsilon : {1.5, 3.0}) {
    std::size_t expansions[2] = {0, 0};
    double bound[2] = {0, 0};
    for (const bool stop : {false, true}) {
      SCOPED_TRACE("epsilon " + std::to_string(epsilon) + (stop ? ", early stop" : ", classic"));
      planner::PlannerOptions o;
      o.epsilon = epsilon;
      o.stop_once_proven = stop;
      FootstepPlanner p = make_planner(hrp2(), lab, o);
      ASSERT_TRUE(p.set_goal(goal).ok());
      const PlanResult r = p.plan(start);
      ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
      EXPECT_GE(r.bound, 1.0);
      EXPECT_LE(r.bound, epsilon);
      EXPECT_EQ(independent_check(r, p.robot(), {&lab, nullptr, false}), "");
      expansions[stop] = r.expansions;
      bound[stop] = r.bound;
    }
    EXPECT_LE(3 * expansions[1], expansions[0]) << expansions[1] << " against " << expansions[0];
    EXPECT_GE(bound[1], bound[0] - 1e-9) << "the classic search ends on a tighter proof";
  }
}

TEST(Planner, StepsOverFlatObstaclesButNeverOntoThem) {
  OccupancyGrid occ = test::free_room(3.0, 1.2, 0.01);
  test::mark(occ, 1.40, 0.0, 1.43, 1.2, kOccOccupied);  // a 3 cm coloured strip across the room
  planner::PlannerOptions o;
  o.epsilon = 3.0;
  o.max_states = 400000;  // a test must end even if the planner regresses
  {
    FootstepPlanner p = make_planner(hrp2(), occ, o, std::nullopt, /*flat=*/true);
    ASSERT_TRUE(p.set_goal(planner::stance_at(2.5, 0.6, 0, Foot::Left, 0.19)).ok());
    const PlanResult r = p.plan(planner::stance_at(0.4, 0.6, 0, Foot::Left, 0.19));
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, true}), "");
  }
  {
    // Without heights an occupied cell may be anything: the strip is a wall and the goal
    // unreachable.
    FootstepPlanner p = make_planner(hrp2(), occ, o, std::nullopt, /*flat=*/false);
    ASSERT_TRUE(p.set_goal(planner::stance_at(2.5, 0.6, 0, Foot::Left, 0.19)).ok());
    const PlanResult r = p.plan(planner::stance_at(0.4, 0.6, 0, Foot::Left, 0.19));
    EXPECT_EQ(r.status, PlanStatus::NoPlan);
    EXPECT_NE(r.reason.find("unreachable"), std::string::npos) << r.reason;
    EXPECT_EQ(r.expansions, 0u) << "the heuristic already knows";
  }
}

TEST(Planner, HeightMapStepsOntoLowStepAndAroundTallBox) {
  const GridSpec g{0, 0, 0.01, 300, 150};
  HeightMap hm = HeightMap::filled(g, 0.0f);
  test::raise(hm, 1.2, 0.0, 3.0, 1.5, 0.10f);     // a 10 cm step up, the whole width
  test::raise(hm, 0.6, 0.68, 0.75, 0.82, 0.40f);  // a tall box in the straight line
  planner::PlannerOptions o;
  o.epsilon = 3.0;
  o.max_states = 400000;
  auto t = planner::Terrain::create(std::nullopt, hm);
  ASSERT_TRUE(t.ok());
  auto p = FootstepPlanner::create(hrp2(), std::move(t.value()), o);
  ASSERT_TRUE(p.ok());
  ASSERT_TRUE(p->set_goal(planner::stance_at(2.2, 0.75, 0, Foot::Left, 0.19)).ok());
  const PlanResult r = p->plan(planner::stance_at(0.2, 0.75, 0, Foot::Left, 0.19));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_EQ(independent_check(r, p->robot(), {nullptr, &hm, false}), "");
  EXPECT_NEAR(r.steps.back().z, 0.10, 1e-6) << "the plan ends on the step";
}

TEST(Planner, DeadlineWithInjectedClockReturnsBestPartialPlan) {
  OccupancyGrid occ = test::free_room(6.0, 3.0, 0.02);
  test::mark(occ, 2.5, 0.0, 2.6, 2.6, kOccOccupied);
  double now = 0;
  planner::Clock clock = [&] {
    return now += 1e-4;  // every look at the clock costs 0.1 ms
  };
  planner::PlannerOptions o;
  o.deadline_s = 0.05;  // 50 ms
  auto t = planner::Terrain::create(occ, std::nullopt);
  auto p = FootstepPlanner::create(hrp2(), std::move(t.value()), o, clock);
  ASSERT_TRUE(p->set_goal(planner::stance_at(5.5, 0.5, 0, Foot::Left, 0.19)).ok());
  const double t0 = now;
  const PlanResult r = p->plan(planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.19));
  EXPECT_TRUE(r.deadline_hit);
  EXPECT_EQ(r.status, PlanStatus::Partial);
  EXPECT_FALSE(r.steps.empty()) << "a partial plan toward the goal";
  EXPECT_LE(r.time_s, 0.05 + 0.001) << "deadline met within 1 ms";
  EXPECT_LE(now - t0, 0.05 + 0.001);
  EXPECT_EQ(independent_check(r, p->robot(), {&occ, nullptr, false}), "");
}

// A growth of the search's tables is allowed only where its predicted time (2.5x the last one,
// plus 0.2 ms) ends before the search's stop.
TEST(Planner, GrowthIsPutOffWhereItWouldRunPastTheStop) {
  EXPECT_TRUE(planner::growth_fits(0.0, 1.0, 0.0));
  EXPECT_TRUE(planner::growth_fits(0.9, 1.0, 0.01));    // done at 0.9252
  EXPECT_FALSE(planner::growth_fits(0.98, 1.0, 0.01));  // would end at 1.0052
  EXPECT_FALSE(planner::growth_fits(0.9999, 1.0, 0.0));
  EXPECT_TRUE(planner::growth_fits(5.0, std::numeric_limits<double>::infinity(), 1.0));
}

// A doubling put off near a search's stop is made at the start of the next search. The search's
// nodes are kept with their capacity, so otherwise every later search would fill them at the same
// point and end there early too. An injected clock (1 us a look) and a 0.5 ms deadline: the first
// search fills its first 4096 nodes just before its stop and may not double them.
TEST(Planner, GrowthPutOffIsMadeAtTheNextSearch) {
  OccupancyGrid occ = test::free_room(6.0, 3.0, 0.02);
  test::mark(occ, 2.5, 0.0, 2.6, 2.6, kOccOccupied);
  double now = 0;
  planner::Clock clock = [&] {
    return now += 1e-6;
  };
  planner::PlannerOptions o;
  o.deadline_s = 0.0005;
  auto t = planner::Terrain::create(occ, std::nullopt);
  auto p = FootstepPlanner::create(hrp2(), std::move(t.value()), o, clock);
  ASSERT_TRUE(p->set_goal(planner::stance_at(5.5, 0.5, 0, Foot::Left, 0.19)).ok());
  const Stance start = planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.19);
  const PlanResult first = p->plan(start);
  EXPECT_TRUE(first.deadline_hit);
  ASSERT_EQ(first.states, 4096u) << "the case this test is built on: a full table, growth refused";
  const PlanResult second = p->plan(start);
  EXPECT_TRUE(second.deadline_hit);
  EXPECT_GT(second.states, 4096u) << "the nodes doubled at the start of the second search";
  EXPECT_LE(second.time_s, o.deadline_s + 0.001);
}

// The search keeps its tables from one call to the next (a new generation each time, and at each
// doubling of the index): what an earlier, larger search left in them changes nothing.
TEST(Planner, TablesKeptFromAnEarlierSearchChangeNothing) {
  OccupancyGrid occ = test::free_room(6.0, 3.0, 0.02);
  test::mark(occ, 2.5, 0.0, 2.6, 2.6, kOccOccupied);
  planner::PlannerOptions o;
  o.max_expansions = 30000;  // the detour: the index doubles several times
  FootstepPlanner warm = make_planner(hrp2(), occ, o);
  FootstepPlanner fresh = make_planner(hrp2(), occ, o);
  ASSERT_TRUE(warm.set_goal(planner::stance_at(5.5, 0.5, 0, Foot::Left, 0.19)).ok());
  ASSERT_TRUE(fresh.set_goal(planner::stance_at(5.5, 0.5, 0, Foot::Left, 0.19)).ok());
  const Stance far = planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.19);
  const Stance near = planner::stance_at(4.0, 1.5, 1.0, Foot::Right, 0.19);
  const PlanResult big = warm.plan(far);
  ASSERT_GT(big.states, 20000u) << "the first search must outgrow the index's first 4096 slots";
  auto same = [](const PlanResult& a, const PlanResult& b) {
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.expansions, b.expansions);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.cost, b.cost);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
      EXPECT_EQ(a.steps[k].foot, b.steps[k].foot) << k;
      EXPECT_EQ(a.steps[k].pose.x, b.steps[k].pose.x) << k;
      EXPECT_EQ(a.steps[k].pose.y, b.steps[k].pose.y) << k;
      EXPECT_EQ(a.steps[k].pose.theta, b.steps[k].pose.theta) << k;
    }
  };
  {
    SCOPED_TRACE("a small search after the large one");
    same(warm.plan(near), fresh.plan(near));
  }
  {
    SCOPED_TRACE("the large search again, on tables it grew itself");
    same(warm.plan(far), big);
  }
}

TEST(Planner, ExpansionBudgetEndsTheSearchLikeADeadline) {
  OccupancyGrid occ = test::free_room(6.0, 3.0, 0.02);
  test::mark(occ, 2.5, 0.0, 2.6, 2.6, kOccOccupied);
  planner::PlannerOptions o;
  o.max_expansions = 200;
  FootstepPlanner p = make_planner(hrp2(), occ, o);
  ASSERT_TRUE(p.set_goal(planner::stance_at(5.5, 0.5, 0, Foot::Left, 0.19)).ok());
  const PlanResult r = p.plan(planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.19));
  EXPECT_EQ(r.status, PlanStatus::Partial);
  EXPECT_TRUE(r.deadline_hit);
  EXPECT_LE(r.expansions, 200u);
  EXPECT_NE(r.reason.find("expansion budget"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.steps.empty());
  EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
  // The same budget, the same plan: nothing depends on the clock.
  const PlanResult again = p.plan(planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.19));
  ASSERT_EQ(again.steps.size(), r.steps.size());
  EXPECT_EQ(again.cost, r.cost);
}

// The free-space table is the exact cost over the planner's lattice on an empty floor, less the
// closing step: never above the cost of a plan (against the exhaustive search), and within a
// step or two of it; across the table's edge too.
TEST(Planner, FreeSpaceTableIsExactOnAnEmptyFloorAndAdmissible) {
  planner::PlannerOptions o = oracle_options();
  o.free_space_heuristic = true;
  const OccupancyGrid occ = test::free_room(1.0, 0.9, 0.02);
  FootstepPlanner p = make_planner(nao(), occ, o);
  const double w = p.robot().stance_width;
  const Stance goal = planner::stance_at(0.62, 0.47, 0.3, Foot::Left, w);
  ASSERT_TRUE(p.set_goal(goal).ok());
  EXPECT_EQ(p.heuristic_at(p.goal()), 0.0);
  test::Prng rng(7);
  for (int k = 0; k < 6; ++k) {
    const Stance start =
        planner::stance_at(rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.7), rng.uniform(-M_PI, M_PI),
                           k % 2 ? Foot::Left : Foot::Right, w);
    auto on = p.lattice_stance(start);
    ASSERT_TRUE(on.ok());
    const double h0 = p.heuristic_at(*on);
    const double oracle = dijkstra_cost(p, start);
    ASSERT_TRUE(std::isfinite(oracle));
    EXPECT_LE(h0, oracle + 1e-9) << "start " << k;
    // What the relaxation leaves out: the closing step (about one), and where the other foot
    // stands and the room's walls (measured: one more step from two of these six starts).
    EXPECT_GE(h0, oracle - 2.5) << "start " << k;
    const PlanResult r = p.plan(start);
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_NEAR(r.cost, oracle, 1e-9) << "epsilon 1 with the table is optimal";
    EXPECT_EQ(r.bound, 1.0);
    EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
  }

  // Admissible across the table's edge too: with a table half a metre each way of the goal, starts
  // on both sides of its edge, against the exhaustive search.
  o.free_space_max_cells = 16 * 51 * 51;
  FootstepPlanner small = make_planner(nao(), occ, o);
  ASSERT_TRUE(small.set_goal(goal).ok());
  for (const auto& [x, y, theta] : {std::tuple{0.16, 0.18, 0.4}, std::tuple{0.22, 0.72, -2.0},
                                    std::tuple{0.18, 0.45, 2.8}, std::tuple{0.84, 0.18, 1.2}}) {
    const Stance start = planner::stance_at(x, y, theta, Foot::Left, w);
    auto on = small.lattice_stance(start);
    ASSERT_TRUE(on.ok());
    const double oracle = dijkstra_cost(small, start);
    EXPECT_LE(small.heuristic_at(*on), oracle + 1e-9) << x << "," << y;
    const PlanResult r = small.plan(start);
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_NEAR(r.cost, oracle, 1e-9) << x << "," << y;
  }
}

// The heuristic is consistent, h(s) <= c(s, s') + h(s') over every step (weighted A* relies on
// it for its bound without re-expansions): random stances in a room with a box (the distance
// field's term), with and without a table small enough that the room crosses its edge.
TEST(Planner, HeuristicIsConsistent) {
  OccupancyGrid occ = test::free_room(1.6, 1.2, 0.02);
  test::mark(occ, 0.7, 0.3, 0.9, 0.8, kOccOccupied);
  test::Prng rng(11);
  // The heading field in blocks of 3 x 3 lattice cells, and of one (positions kept exactly).
  for (const auto& [table, heading, cell] :
       {std::tuple{false, false, 0.0}, std::tuple{true, false, 0.0}, std::tuple{false, true, 0.06},
        std::tuple{true, true, 0.06}, std::tuple{true, true, 0.02}}) {
    planner::PlannerOptions o;
    o.lattice_xy = 0.02;
    o.heading_bins = 16;
    o.free_space_heuristic = table;
    o.heading_heuristic = heading;
    if (heading) o.heading_cell = cell;
    o.free_space_max_cells = 16 * 51 * 51;  // half a metre each way of the goal
    FootstepPlanner p = make_planner(nao(), occ, o);
    const double w = p.robot().stance_width;
    ASSERT_TRUE(p.set_goal(planner::stance_at(1.3, 0.6, 0.3, Foot::Left, w)).ok());
    int checked = 0;
    for (int k = 0; k < 600; ++k) {
      const Stance s =
          planner::stance_at(rng.uniform(0.1, 1.5), rng.uniform(0.1, 1.1), rng.uniform(-M_PI, M_PI),
                             k % 2 ? Foot::Left : Foot::Right, w);
      auto on = p.lattice_stance(s);
      if (!on.ok()) continue;
      const double hs = p.heuristic_at(*on);
      for (const auto& [next, c] : p.successors(*on)) {
        EXPECT_LE(hs, c + p.heuristic_at(next) + 1e-9)
            << (table ? "with" : "without") << " table, " << (heading ? "with" : "without")
            << " heading field (" << cell << " m blocks)";
        ++checked;
      }
    }
    EXPECT_GT(checked, 3000);
    // Near the goal, where the goal test closes: h is no more than the closing steps' cost (the
    // goal entry's f), one step or a pair (not with the heading field).
    int pairs = 0, singles = 0;
    for (int k = 0; k < 1500; ++k) {
      const Stance s =
          planner::stance_at(1.3 + rng.uniform(-0.12, 0.12), 0.6 + rng.uniform(-0.12, 0.12),
                             0.3 + rng.uniform(-0.5, 0.5), k % 2 ? Foot::Left : Foot::Right, w);
      auto on = p.lattice_stance(s);
      if (!on.ok()) continue;
      planner::Footstep closing[2];
      int count = 0;
      double closing_cost = 0;
      if (!p.goal_test(*on, closing, count, closing_cost)) continue;
      EXPECT_LE(p.heuristic_at(*on), closing_cost + 1e-9)
          << count << " closing steps, " << (table ? "with" : "without") << " table, "
          << (heading ? "with" : "without") << " heading field";
      (count == 2 ? pairs : singles) += 1;
    }
    // Measured: 79 to 126 pairs without the heading field, which turns the pair off; 60 to 86
    // single steps.
    if (heading) {
      EXPECT_EQ(pairs, 0);
    } else {
      EXPECT_GT(pairs, 40);
    }
    EXPECT_GT(singles, 30);
  }
}

// Where the other foot's goal pose is a step away but the last-placed foot is off its own, the
// goal test closes with two exact steps; the plan is optimal against the exhaustive search (whose
// goal test is the planner's), two steps long, every step valid by the independent check.
TEST(Planner, ClosesWithAPairOfExactStepsWhereOneCannot) {
  planner::PlannerOptions o = oracle_options();
  const OccupancyGrid occ = test::free_room(0.9, 0.8, 0.02);
  for (const bool table : {false, true}) {
    o.free_space_heuristic = table;
    FootstepPlanner p = make_planner(nao(), occ, o);
    const double w = p.robot().stance_width;
    const Stance goal = planner::stance_at(0.6, 0.4, 0.0, Foot::Left, w);
    ASSERT_TRUE(p.set_goal(goal).ok());
    // Both feet 6 cm behind the goal: the left, placed last, is out of the tolerance (4 cm), and
    // the right's goal pose is a long step ahead of it.
    const Stance start = planner::stance_at(0.54, 0.4, 0.0, Foot::Left, w);
    auto on = p.lattice_stance(start);
    ASSERT_TRUE(on.ok());
    planner::Footstep closing[2];
    int count = 0;
    double closing_cost = 0;
    ASSERT_TRUE(p.goal_test(*on, closing, count, closing_cost));
    EXPECT_EQ(count, 2);
    const PlanResult r = p.plan(start);
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_NEAR(r.cost, dijkstra_cost(p, start), 1e-9);
    EXPECT_LE(r.cost, closing_cost + 1e-9);
    EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
    // Two steps, as the pair offers (two library steps into the tolerance tie with it here), and
    // both feet within the tolerance of the goal as the planner holds it (snapped to its lattice).
    ASSERT_EQ(r.steps.size(), 2u);
    const Stance end = planner::stance_after(r.start, r.steps);
    for (const Foot f : {Foot::Left, Foot::Right}) {
      EXPECT_LE(std::hypot(end.foot(f).x - p.goal().foot(f).x, end.foot(f).y - p.goal().foot(f).y),
                o.goal_tolerance_xy + 1e-9);
    }
    EXPECT_NEAR(std::hypot(p.goal().left.x - goal.left.x, p.goal().left.y - goal.left.y), 0, 0.02);
  }
}

// The heading field is a lower bound on the cost to go, walls included: against the exhaustive
// search over whole stances from random starts in a room that a wall splits (the field's wall
// test is what keeps the relaxed robot from stepping through it: without it the bound is the
// same as in the open room), and again after the wall grows through terrain_changed (the field
// is seeded again). Epsilon = 1 with it stays optimal.
TEST(HeadingField, LowerBoundAgainstExhaustiveSearchAcrossWalls) {
  planner::PlannerOptions o = oracle_options();
  o.heading_heuristic = true;
  o.heading_cell = 0.04;
  OccupancyGrid open_room = test::free_room(0.9, 0.8, 0.02);
  OccupancyGrid occ = open_room;
  test::mark(occ, 0.38, 0.0, 0.44, 0.5, kOccOccupied);  // from below: go round its top
  FootstepPlanner p = make_planner(nao(), occ, o);
  FootstepPlanner open_p = make_planner(nao(), open_room, o);
  const double w = p.robot().stance_width;
  const Stance goal = planner::stance_at(0.72, 0.25, 0.0, Foot::Left, w);
  ASSERT_TRUE(p.set_goal(goal).ok());
  ASSERT_TRUE(open_p.set_goal(goal).ok());
  test::Prng rng(5);
  double walled_sum = 0, open_sum = 0;
  int checked = 0;
  while (checked < 3) {
    const Stance start = planner::stance_at(rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.7),
                                            rng.uniform(-M_PI, M_PI), Foot::Left, w);
    auto on = p.lattice_stance(start);
    if (!on.ok()) continue;
    ++checked;
    const double bound = p.heading_lower_bound(*on);
    const double oracle = dijkstra_cost(p, start);
    ASSERT_TRUE(std::isfinite(oracle));
    EXPECT_GT(bound, 0.0);
    EXPECT_LE(bound, oracle + 1e-9) << "start " << checked;
    walled_sum += bound;
    open_sum += open_p.heading_lower_bound(*open_p.lattice_stance(start));
    const PlanResult r = p.plan(start);
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_NEAR(r.cost, oracle, 1e-9) << "epsilon 1 with the heading field is optimal";
    EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
  }
  EXPECT_GT(walled_sum, open_sum + 1.0) << "the wall must count";

  // The wall grows after the planner was made (a narrower gap above it): the field follows the
  // map.
  const Stance start = planner::stance_at(0.16, 0.3, 0.0, Foot::Left, w);
  const double before = p.heading_lower_bound(*p.lattice_stance(start));
  const test::CellBox box = test::mark(occ, 0.38, 0.5, 0.44, 0.56, kOccOccupied);
  *p.mutable_terrain().mutable_occupancy() = occ;
  p.terrain_changed(box.i0, box.j0, box.i1, box.j1);
  const double after = p.heading_lower_bound(*p.lattice_stance(start));
  const double oracle = dijkstra_cost(p, start);
  EXPECT_GT(after, before);
  EXPECT_LE(after, oracle + 1e-9);
  const PlanResult r = p.plan(start);
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_NEAR(r.cost, oracle, 1e-9);
}

// Where walls make the robot turn back and forth (a zig-zag through gaps at alternating ends),
// the turns are the cost that the distance field and the table do not see: weighted A* with the
// heading field finds the plan with a fraction of the expansions, and the plan is valid.
TEST(HeadingField, ZigZagThroughGapsTakesFarFewerExpansions) {
  OccupancyGrid occ = test::free_room(2.4, 2.0, 0.02);
  test::mark(occ, 1.2, 0.0, 1.3, 1.2, kOccOccupied);
  planner::PlannerOptions o;
  o.lattice_xy = 0.02;
  o.heading_bins = 24;
  o.epsilon = 2.0;
  std::size_t expansions[2] = {0, 0};
  for (const bool heading : {false, true}) {
    o.heading_heuristic = heading;
    FootstepPlanner p = make_planner(hrp2(), occ, o);
    const double w = p.robot().stance_width;
    ASSERT_TRUE(p.set_goal(planner::stance_at(2.0, 0.4, 0.0, Foot::Left, w)).ok());
    const PlanResult r = p.plan(planner::stance_at(0.4, 0.4, 0.0, Foot::Left, w));
    ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
    EXPECT_GE(r.bound, 1.0);
    EXPECT_LE(r.bound, 2.0);
    EXPECT_EQ(independent_check(r, p.robot(), {&occ, nullptr, false}), "");
    expansions[heading] = r.expansions;
  }
  EXPECT_LT(3 * expansions[1], expansions[0])
      << "with " << expansions[1] << ", without " << expansions[0];
}

// The turning case that the closed loop met: the goal 0.8 m away, behind the robot's left
// shoulder, so it must turn before walking. With the table, epsilon = 1 is optimal and cheap.
TEST(Planner, FreeSpaceTableGuidesTheTurnsNearTheGoal) {
  const RobotModel robot = hrp2();
  const double w = robot.stance_width;
  const OccupancyGrid occ = test::free_room(4.0, 4.0, 0.02);
  const Stance start = planner::stance_at(3.79, 2.63, 1.17, Foot::Left, w);
  const Stance goal = planner::stance_at(3.20, 3.18, 0.94, Foot::Left, w);
  planner::PlannerOptions plain;
  plain.epsilon = 1.5;
  FootstepPlanner a = make_planner(robot, occ, plain);
  ASSERT_TRUE(a.set_goal(goal).ok());
  const PlanResult bounded = a.plan(start);
  ASSERT_EQ(bounded.status, PlanStatus::Found) << bounded.reason;
  planner::PlannerOptions with_table;
  with_table.epsilon = 1.0;
  with_table.free_space_heuristic = true;
  FootstepPlanner b = make_planner(robot, occ, with_table);
  ASSERT_TRUE(b.set_goal(goal).ok());
  const PlanResult guided = b.plan(start);
  ASSERT_EQ(guided.status, PlanStatus::Found) << guided.reason;
  EXPECT_EQ(independent_check(guided, b.robot(), {&occ, nullptr, false}), "");
  EXPECT_EQ(guided.bound, 1.0) << "the table is a proven lower bound";
  EXPECT_EQ(bounded.bound, 1.5);
  EXPECT_LE(50 * guided.expansions, bounded.expansions)
      << guided.expansions << " vs " << bounded.expansions;
  // The two lattices differ (the map's and the goal's frame), so the costs agree only roughly:
  // the optimal plan on one is no dearer than the 1.5-bounded plan on the other, within a step.
  EXPECT_LE(guided.cost, bounded.cost + 1.0);
}

TEST(Planner, BadInputsAreClearErrors) {
  OccupancyGrid occ = test::free_room(2.0, 2.0, 0.02);
  test::mark(occ, 0.9, 0.9, 1.1, 1.1, kOccOccupied);
  FootstepPlanner p = make_planner(nao(), occ);
  auto off = p.set_goal(planner::stance_at(5.0, 5.0, 0, Foot::Left, 0.1));
  ASSERT_FALSE(off.ok());
  EXPECT_NE(off.message().find("leaves the map"), std::string::npos) << off.message();
  auto inside = p.set_goal(planner::stance_at(1.0, 1.0, 0, Foot::Left, 0.1));
  ASSERT_FALSE(inside.ok());
  EXPECT_NE(inside.message().find("occupied"), std::string::npos);
  ASSERT_TRUE(p.set_goal(planner::stance_at(1.6, 1.6, 0, Foot::Left, 0.1)).ok());
  const PlanResult r = p.plan(planner::stance_at(1.0, 1.0, 0, Foot::Left, 0.1));
  EXPECT_EQ(r.status, PlanStatus::NoPlan);
  EXPECT_NE(r.reason.find("start"), std::string::npos) << r.reason;
  EXPECT_FALSE(planner::parse_stance("1,2", 0.1).ok());
  EXPECT_FALSE(planner::parse_stance("1,2,3,up", 0.1).ok());
  EXPECT_FALSE(planner::Terrain::create(std::nullopt, std::nullopt).ok());
}

TEST(Planner, EnclosedGoalIsUnreachable) {
  OccupancyGrid occ = test::free_room(3.0, 3.0, 0.02);
  test::mark(occ, 1.5, 1.5, 2.6, 1.6, kOccOccupied);
  test::mark(occ, 1.5, 2.5, 2.6, 2.6, kOccOccupied);
  test::mark(occ, 1.5, 1.5, 1.6, 2.6, kOccOccupied);
  test::mark(occ, 2.5, 1.5, 2.6, 2.6, kOccOccupied);
  FootstepPlanner p = make_planner(nao(), occ);
  ASSERT_TRUE(p.set_goal(planner::stance_at(2.05, 2.05, 0, Foot::Left, 0.1)).ok());
  const PlanResult r = p.plan(planner::stance_at(0.5, 0.5, 0, Foot::Left, 0.1));
  EXPECT_EQ(r.status, PlanStatus::NoPlan);
  EXPECT_NE(r.reason.find("unreachable"), std::string::npos);
}

// Where the robot stands after taking the first `n` steps of a plan.
Stance after_steps(const PlanResult& plan, std::size_t n) {
  return planner::stance_after(plan.start, std::span(plan.steps).first(n));
}

// An obstacle square of 0.3 m put on the planner's map around `at`, and reported to it.
void block_around(FootstepPlanner& p, const planner::FootPose& at) {
  const auto box = test::mark(*p.mutable_terrain().mutable_occupancy(), at.x - 0.15, at.y - 0.15,
                              at.x + 0.15, at.y + 0.15, kOccOccupied);
  p.terrain_changed(box.i0, box.j0, box.i1, box.j1);
}

// The replan tests' planner: HRP-2 at epsilon 3 (reuse_epsilon 3) in an empty corridor `length`
// metres long and 2 m wide at 1 cm, its goal 0.5 m from the far end; plans start 0.4 m in.
planner::PlannerOptions corridor_options() {
  planner::PlannerOptions o;
  o.epsilon = 3.0;
  o.reuse_epsilon = 3.0;
  o.repair_expansions = 2000;  // the detour repair on
  return o;
}
FootstepPlanner corridor_planner(double length, planner::PlannerOptions o = corridor_options()) {
  FootstepPlanner p = make_planner(hrp2(), test::free_room(length, 2.0, 0.01), o);
  EXPECT_TRUE(p.set_goal(planner::stance_at(length - 0.5, 1.0, 0, Foot::Left, 0.19)).ok());
  return p;
}
const Stance kCorridorStart = planner::stance_at(0.4, 1.0, 0, Foot::Left, 0.19);

TEST(Planner, ReplanReusesThePlanAndHandlesObstacleAndGoalMoves) {
  planner::PlannerOptions o = corridor_options();
  o.max_states = 400000;
  FootstepPlanner p = corridor_planner(4.0, o);
  const PlanResult first = p.plan(kCorridorStart);
  ASSERT_EQ(first.status, PlanStatus::Found);
  ASSERT_GE(first.steps.size(), 6u);

  // The robot takes two steps: the rest of the plan is kept, without a search.
  const Stance after = after_steps(first, 2);
  const PlanResult kept = p.replan(after, first);
  ASSERT_EQ(kept.status, PlanStatus::Found);
  EXPECT_TRUE(kept.reused);
  EXPECT_EQ(kept.expansions, 0u);
  EXPECT_EQ(kept.steps.size(), first.steps.size() - 2);
  EXPECT_LE(kept.bound, o.reuse_epsilon);

  // An obstacle lands on the plan: the replan is valid, and within the bound of a fresh plan.
  block_around(p, first.steps[first.steps.size() / 2].pose);
  const PlanResult around = p.replan(after, first);
  ASSERT_EQ(around.status, PlanStatus::Found) << around.reason;
  EXPECT_FALSE(around.reused);
  EXPECT_EQ(independent_check(around, p.robot(), {p.mutable_terrain().occupancy(), nullptr, false}),
            "");
  const PlanResult fresh = p.plan(after);
  ASSERT_EQ(fresh.status, PlanStatus::Found);
  EXPECT_LE(around.cost, o.epsilon * fresh.cost / std::min(1.0, fresh.bound) + 1e-9);

  // The goal moves: the replan reaches the new goal.
  ASSERT_TRUE(p.set_goal(planner::stance_at(3.4, 1.3, 0.3, Foot::Left, 0.19)).ok());
  const PlanResult moved = p.replan(after, around);
  ASSERT_EQ(moved.status, PlanStatus::Found) << moved.reason;
  EXPECT_EQ(independent_check(moved, p.robot(), {p.mutable_terrain().occupancy(), nullptr, false}),
            "");
  EXPECT_TRUE(p.at_goal(planner::stance_after(moved.start, moved.steps)));
}

// A box lands on the plan early on a long walk: the replan steps around it and back onto the old
// plan's tail (the detour repair) instead of planning the rest again. The repaired plan passes the
// independent check, keeps the old steps before and after the detour, is within the reuse bound
// and within the weighted bound of a fresh plan, and takes fewer expansions than one. With the
// repair turned off the same replan is the seeded full search.
TEST(Planner, BlockedPlanIsRepairedAroundTheObstacle) {
  const planner::PlannerOptions o = corridor_options();
  FootstepPlanner p = corridor_planner(7.0, o);
  const PlanResult first = p.plan(kCorridorStart);
  ASSERT_EQ(first.status, PlanStatus::Found);
  ASSERT_GE(first.steps.size(), 16u);
  const Stance after = after_steps(first, 2);
  block_around(p, first.steps[first.steps.size() / 3].pose);

  const PlanResult around = p.replan(after, first);
  ASSERT_EQ(around.status, PlanStatus::Found) << around.reason;
  EXPECT_TRUE(around.reused);
  EXPECT_EQ(independent_check(around, p.robot(), {p.mutable_terrain().occupancy(), nullptr, false}),
            "");
  EXPECT_LE(around.bound, o.reuse_epsilon);
  // The old plan's last steps are the repaired plan's last steps.
  ASSERT_GE(around.reused_steps, 8u);
  for (std::size_t i = 1; i <= 4; ++i) {
    const auto& a = around.steps[around.steps.size() - i];
    const auto& b = first.steps[first.steps.size() - i];
    EXPECT_EQ(a.foot, b.foot);
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
    EXPECT_NEAR(a.pose.y, b.pose.y, 1e-9);
  }
  const PlanResult fresh = p.plan(after);
  ASSERT_EQ(fresh.status, PlanStatus::Found);
  EXPECT_LE(around.cost, o.epsilon * fresh.cost + 1e-9);
  EXPECT_LT(around.expansions, fresh.expansions);

  p.mutable_options().repair_expansions = 0;
  const PlanResult searched = p.replan(after, first);
  ASSERT_EQ(searched.status, PlanStatus::Found) << searched.reason;
  EXPECT_FALSE(searched.reused);
  EXPECT_EQ(
      independent_check(searched, p.robot(), {p.mutable_terrain().occupancy(), nullptr, false}),
      "");
}

// The lab room of the benchmarks (4 m x 4 m at 1 cm, two boxes), HRP-2 at epsilon 3 across it;
// after two steps a 0.3 m box lands on the plan's middle step, next to the room's wall. The
// detour may end anywhere its last foot lets the other step onto the old plan's tail: the
// repaired plan is valid, keeps the tail, and is within the reuse bound and the weighted bound of
// a fresh plan. (It spent a twelfth of a fresh plan's expansions, 46 against 1 542, until a search
// at epsilon > 1 stopped once its plan was proven within epsilon: the fresh plan now takes 115,
// and this detour 737. docs/PERFORMANCE.md, "the early stop".)
TEST(Planner, RepairStepsOntoTheTailFromWhereTheDetourEnds) {
  FootstepPlanner p = make_planner(hrp2(), test::lab_room(), corridor_options());
  ASSERT_TRUE(p.set_goal(planner::stance_at(3.5, 3.5, M_PI / 4, Foot::Left, 0.19)).ok());
  const PlanResult first = p.plan(planner::stance_at(0.5, 0.5, M_PI / 4, Foot::Left, 0.19));
  ASSERT_EQ(first.status, PlanStatus::Found) << first.reason;
  ASSERT_GE(first.steps.size(), 16u);
  const Stance after = after_steps(first, 2);
  block_around(p, first.steps[first.steps.size() / 2].pose);

  const PlanResult around = p.replan(after, first);
  ASSERT_EQ(around.status, PlanStatus::Found) << around.reason;
  EXPECT_TRUE(around.reused);
  EXPECT_EQ(independent_check(around, p.robot(), {p.mutable_terrain().occupancy(), nullptr, false}),
            "");
  EXPECT_LE(around.bound, corridor_options().reuse_epsilon);
  ASSERT_GE(around.reused_steps, 6u);
  const auto& a = around.steps.back();
  const auto& b = first.steps.back();
  EXPECT_EQ(a.foot, b.foot);
  EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
  EXPECT_NEAR(a.pose.y, b.pose.y, 1e-9);
  const PlanResult fresh = p.plan(after);
  ASSERT_EQ(fresh.status, PlanStatus::Found);
  EXPECT_LE(around.cost, corridor_options().epsilon * fresh.cost + 1e-9);
}

// A new frame of the map handed over whole: the planner takes the cells that changed and plans
// as one made on that map does; a map of another kind or grid is refused, the terrain untouched.
TEST(Planner, UpdateMapsEqualsAPlannerOnTheNewMap) {
  OccupancyGrid before = test::free_room(3.0, 2.0, 0.02);
  OccupancyGrid after = before;
  test::mark(after, 1.3, 0.4, 1.6, 1.6, kOccOccupied);
  planner::PlannerOptions o;
  o.epsilon = 3.0;
  const Stance start = planner::stance_at(0.4, 1.0, 0, Foot::Left, 0.19);
  const Stance goal = planner::stance_at(2.6, 1.0, 0, Foot::Left, 0.19);
  FootstepPlanner updated = make_planner(hrp2(), before, o);
  ASSERT_TRUE(updated.set_goal(goal).ok());
  const PlanResult straight = updated.plan(start);
  ASSERT_EQ(straight.status, PlanStatus::Found);
  ASSERT_TRUE(updated.update_maps(&after, nullptr).ok());
  FootstepPlanner fresh = make_planner(hrp2(), after, o);
  ASSERT_TRUE(fresh.set_goal(goal).ok());
  const PlanResult a = updated.plan(start), b = fresh.plan(start);
  ASSERT_EQ(a.status, PlanStatus::Found) << a.reason;
  ASSERT_EQ(b.status, PlanStatus::Found) << b.reason;
  EXPECT_NEAR(a.cost, b.cost, 1e-9);
  EXPECT_GT(a.cost, straight.cost);  // the wall forces a detour
  EXPECT_EQ(independent_check(a, updated.robot(), {&after, nullptr, false}), "");

  HeightMap heights = HeightMap::filled(after.grid, 0.0f);
  EXPECT_FALSE(updated.update_maps(&after, &heights).ok());  // it has no height map
  OccupancyGrid other = test::free_room(2.0, 2.0, 0.02);
  EXPECT_FALSE(updated.update_maps(&other, nullptr).ok());
  EXPECT_NEAR(updated.plan(start).cost, a.cost, 1e-9);
}

TEST(Planner, JoystickSidestepsAnObstacleAhead) {
  OccupancyGrid occ = test::free_room(3.0, 3.0, 0.01);
  FootstepPlanner p = make_planner(hrp2(), occ);
  const Stance here = planner::stance_at(1.0, 1.5, 0, Foot::Left, 0.19);
  auto open_step = p.joystick_step(here, 1.0, 0.0, 0.0);
  ASSERT_TRUE(open_step.ok());
  EXPECT_GT(open_step->pose.x - here.right.x, 0.15) << "free ahead: a long forward step";
  test::mark(*p.mutable_terrain().mutable_occupancy(), 1.3, 1.25, 1.5, 1.75, kOccOccupied);
  p.terrain_changed(0, 0, 299, 299);
  auto side = p.joystick_step(here, 1.0, 0.0, 0.0);
  ASSERT_TRUE(side.ok());
  const double forward = side->pose.x - here.right.x;
  const double lateral = std::abs(side->pose.y - here.right.y);
  EXPECT_LE(forward, 0.011) << "blocked ahead: no forward progress";
  EXPECT_GT(lateral, 0.02) << "a side step";
}

// A map edit for the field's repair: a random box, corner in [0.3, x_max] x [0.2, y_max] and
// size up to w_max x h_max, marked occupied, or free every third round; the changed cells.
struct EditRange {
  double x_max, y_max, w_max, h_max;
};
test::CellBox edit_random_box(OccupancyGrid& occ, test::Prng& rng, int round,
                              const EditRange& range) {
  const double x = rng.uniform(0.3, range.x_max), y = rng.uniform(0.2, range.y_max);
  const double w = rng.uniform(0.05, range.w_max), h = rng.uniform(0.05, range.h_max);
  return test::mark(occ, x, y, x + w, y + h, round % 3 == 2 ? kOccFree : kOccOccupied);
}

// A room of free 2 cm cells with one occupied wall box {x0, y0, x1, y1}, as planner terrain.
planner::Terrain walled_room(double w, double h, const std::array<double, 4>& wall) {
  OccupancyGrid occ = test::free_room(w, h, 0.02);
  test::mark(occ, wall[0], wall[1], wall[2], wall[3], kOccOccupied);
  return std::move(planner::Terrain::create(occ, std::nullopt).value());
}

// Also with field cells of 2 x 2 map cells, whose walls a repair must recompute from the map
// cells under them.
TEST(DistanceField, IncrementalUpdateEqualsRebuild) {
  for (const std::uint32_t factor : {1u, 2u}) {
    SCOPED_TRACE("field cells of " + std::to_string(factor) + " map cells");
    test::Prng rng(test::test_seeds({3}).front());
    planner::Terrain terrain = walled_room(3.0, 2.0, {1.0, 0.0, 1.1, 1.4});
    const RobotModel r = hrp2();
    planner::DistanceField incremental;
    incremental.build(terrain, r, {{2.5, 1.0}, {2.5, 1.2}}, factor);
    incremental.settle(std::numeric_limits<double>::infinity());
    for (int round = 0; round < 6; ++round) {
      const auto box =
          edit_random_box(*terrain.mutable_occupancy(), rng, round, {2.5, 1.8, 0.5, 0.3});
      if (box.i0 > box.i1) continue;
      incremental.update_cells(terrain, box.i0, box.j0, box.i1, box.j1);
      planner::DistanceField fresh;
      fresh.build(terrain, r, {{2.5, 1.0}, {2.5, 1.2}}, factor);
      fresh.settle(std::numeric_limits<double>::infinity());
      for (double qy = 0.01; qy < 2.0; qy += 0.02) {
        for (double qx = 0.01; qx < 3.0; qx += 0.02) {
          const double a = incremental.lower_bound(qx, qy), b = fresh.lower_bound(qx, qy);
          if (std::isinf(a) || std::isinf(b)) {
            ASSERT_EQ(std::isinf(a), std::isinf(b))
                << "at " << qx << ", " << qy << " round " << round;
          } else {
            ASSERT_NEAR(a, b, 1e-9) << "at " << qx << ", " << qy << " round " << round;
          }
        }
      }
      EXPECT_LT(incremental.cells_updated(),
                terrain.primary_grid().cell_count() / (factor * factor))
          << "repair touched fewer cells than a rebuild";
    }
  }
}

// Against the true geodesic distance round a wall (from the wall's end corner, in closed form):
// at any field cell size the field's bound stays below it, and it loses no more than the cells'
// size allows (the grid metric's factor and a few cells). The wall is four field cells thick at
// the coarsest, so no knight move of the field steps over it.
TEST(DistanceField, BoundsTheGeodesicAtEveryCellSize) {
  OccupancyGrid occ = test::free_room(3.0, 2.0, 0.01);
  test::mark(occ, 1.4, 0.0, 1.6, 1.4, kOccOccupied);  // 20 cm thick, from the bottom edge
  auto t = planner::Terrain::create(occ, std::nullopt);
  ASSERT_TRUE(t.ok());
  const RobotModel r = hrp2();
  const planner::Vec2 goal{2.4, 0.5};
  // The field's walls are the occupied cells (no height: unpassable), so a point that does not
  // see the goal past the wall reaches it over the wall's top corners, (1.4, 1.4) and (1.6, 1.4):
  // over the right one alone when it sees that one.
  auto sees = [](double ax, double ay, double bx, double by) {
    for (int k = 0; k <= 2000; ++k) {
      const double u = k / 2000.0, x = ax + u * (bx - ax), y = ay + u * (by - ay);
      if (x > 1.4 + 1e-9 && x < 1.6 - 1e-9 && y < 1.4 - 1e-9) return false;
    }
    return true;
  };
  auto geodesic = [&](double x, double y) {
    if (sees(x, y, goal.x, goal.y)) return std::hypot(x - goal.x, y - goal.y);
    const double from_right = std::hypot(1.6 - goal.x, 1.4 - goal.y);
    if (sees(x, y, 1.6, 1.4)) return std::hypot(x - 1.6, y - 1.4) + from_right;
    return std::hypot(x - 1.4, y - 1.4) + 0.2 + from_right;
  };
  for (const std::uint32_t factor : {1u, 2u, 5u}) {
    SCOPED_TRACE("field cells of " + std::to_string(factor) + " cm");
    planner::DistanceField field;
    field.build(*t, r, {goal}, factor);
    field.settle(std::numeric_limits<double>::infinity());
    const double cell = 0.01 * factor;
    EXPECT_DOUBLE_EQ(field.resolution(), cell);
    for (double y = 0.05; y < 1.95; y += 0.1) {
      for (double x = 0.05; x < 2.95; x += 0.1) {
        if (x > 1.35 && x < 1.65 && y < 1.45) continue;  // on or beside the wall
        const double truth = geodesic(x, y), bound = field.lower_bound(x, y);
        ASSERT_TRUE(std::isfinite(bound)) << x << ", " << y;
        EXPECT_LE(bound, truth + 1e-9) << x << ", " << y;
        // 16-connected: within 2.75 % of the length, less two cell diagonals at the ends (the
        // bound's slack) and two more for where the path meets the corners.
        EXPECT_GE(bound, truth / 1.0275 - 4 * cell * M_SQRT2 - 1e-9) << x << ", " << y;
      }
    }
  }
  // A wall across the room with a slit one map cell wide: a field cell over the slit is no wall,
  // so the far side stays reachable at every cell size, and no dearer than a way through the slit.
  OccupancyGrid slit = test::free_room(3.0, 2.0, 0.01);
  test::mark(slit, 1.4, 0.0, 1.6, 0.99, kOccOccupied);  // cell centres up to 0.985 m
  test::mark(slit, 1.4, 1.0, 1.6, 2.0, kOccOccupied);  // from 1.005 m: the slit is the row at 0.995
  auto ts = planner::Terrain::create(slit, std::nullopt);
  ASSERT_TRUE(ts.ok());
  for (const std::uint32_t factor : {1u, 2u, 5u}) {
    SCOPED_TRACE("slit, field cells of " + std::to_string(factor) + " cm");
    planner::DistanceField field;
    field.build(*ts, r, {goal}, factor);
    field.settle(std::numeric_limits<double>::infinity());
    for (const auto& [x, y] : {std::pair{0.3, 0.3}, std::pair{0.5, 1.7}, std::pair{1.2, 1.0}}) {
      const double through =
          std::hypot(x - 1.4, y - 1.0) + 0.2 + std::hypot(1.6 - goal.x, 1.0 - goal.y);
      const double bound = field.lower_bound(x, y);
      ASSERT_TRUE(std::isfinite(bound)) << x << ", " << y;
      EXPECT_LE(bound, through + 0.02) << x << ", " << y;
    }
  }
}

// Settled only out to a radius, the field a search sees must be the whole field capped at its
// frontier, min(d, F) (distance_field.h: admissible and consistent), and a repair must keep it so
// without settling farther. Checked through lower_bound(), which is monotone in the distance:
// bound(min(d, F)) = min(bound(d), bound(F)).
TEST(DistanceField, SettledLazilyItIsTheWholeFieldCappedAtItsFrontier) {
  for (const std::uint64_t seed : test::test_seeds({7, 8})) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Prng rng(seed);
    planner::Terrain terrain = walled_room(6.0, 3.0, {4.0, 0.0, 4.1, 2.0});
    const RobotModel r = hrp2();
    const std::vector<planner::Vec2> goals = {{5.0, 1.0}, {5.0, 1.2}};
    constexpr double kAll = std::numeric_limits<double>::infinity();
    auto check = [&](const planner::DistanceField& lazy, const planner::DistanceField& whole,
                     const char* when) {
      SCOPED_TRACE(when);
      double cap = 0;  // bound(F): the largest finite value of the capped field
      for (double qy = 0.01; qy < 3.0; qy += 0.02) {
        for (double qx = 0.01; qx < 6.0; qx += 0.02) {
          const double a = lazy.lower_bound(qx, qy);
          if (std::isfinite(a)) cap = std::max(cap, a);
        }
      }
      for (double qy = 0.01; qy < 3.0; qy += 0.02) {
        for (double qx = 0.01; qx < 6.0; qx += 0.02) {
          const double a = lazy.lower_bound(qx, qy), b = whole.lower_bound(qx, qy);
          const double expected = std::isinf(lazy.frontier()) ? b : std::min(b, cap);
          if (std::isinf(a) || std::isinf(expected)) {
            ASSERT_EQ(a, expected) << "at " << qx << ", " << qy;
          } else {
            // The same shortest paths, their lengths summed in another order.
            ASSERT_NEAR(a, expected, 1e-9) << "at " << qx << ", " << qy;
          }
        }
      }
    };
    // Field cells of 2 x 2 map cells on odd seeds (the defaults: one of each).
    const std::uint32_t factor = seed % 2 ? 2 : 1;
    planner::DistanceField whole, lazy;
    whole.build(terrain, r, goals, factor);
    whole.settle(kAll);
    lazy.build(terrain, r, goals, factor);
    EXPECT_EQ(lazy.frontier(), 0.0) << "a build settles nothing";
    const double sx = rng.uniform(4.3, 4.7), sy = rng.uniform(0.3, 2.7);
    lazy.settle_around(sx, sy);
    EXPECT_EQ(lazy.lower_bound(sx, sy), whole.lower_bound(sx, sy)) << "the start is settled";
    const double frontier = lazy.frontier();
    ASSERT_TRUE(std::isfinite(frontier)) << "1.5 d + 1 m from near the goal: not the whole room";
    EXPECT_GE(frontier, 1.0);
    EXPECT_LT(lazy.cells_updated(), whole.cells_updated()) << "it settled less than the whole";
    check(lazy, whole, "after settle_around");
    for (int round = 0; round < 5; ++round) {
      const auto box =
          edit_random_box(*terrain.mutable_occupancy(), rng, round, {5.5, 2.8, 0.6, 0.4});
      if (box.i0 > box.i1) continue;
      whole.update_cells(terrain, box.i0, box.j0, box.i1, box.j1);
      lazy.update_cells(terrain, box.i0, box.j0, box.i1, box.j1);
      EXPECT_EQ(lazy.frontier(), frontier) << "a repair settles as far as before, no farther";
      check(lazy, whole, ("after edit " + std::to_string(round)).c_str());
    }
    lazy.settle(kAll);
    EXPECT_EQ(lazy.frontier(), kAll);
    check(lazy, whole, "settled to the end");
  }
}

// On an occupancy grid alone, a foothold in open floor is decided by the clearance layer, not by
// the sole's exact coverage: it must give what the coverage gives, next to obstacles and unknown
// cells and at the map's edge (the same terrain without the layer takes the exact path). Both
// must give what the sole's covered cells, read one by one from the map, give (the exact path
// reads a row's cells as words of a bit layer; the map is 300 cells wide, so rows cross words).
TEST(Terrain, FootholdFromTheClearanceLayerEqualsTheExactCoverage) {
  for (const std::uint64_t seed : test::test_seeds({9})) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Prng rng(seed);
    OccupancyGrid occ = test::free_room(3.0, 2.0, 0.01);
    for (int k = 0; k < 10; ++k) {
      const double x = rng.uniform(0, 2.8), y = rng.uniform(0, 1.8);
      test::mark(occ, x, y, x + rng.uniform(0.01, 0.3), y + rng.uniform(0.01, 0.3),
                 k % 3 == 0 ? kOccUnknown : kOccOccupied);
    }
    auto with_layer = planner::Terrain::create(occ, std::nullopt);
    auto exact = planner::Terrain::create(occ, std::nullopt);
    ASSERT_TRUE(with_layer.ok() && exact.ok());
    const RobotModel r = hrp2();
    with_layer->set_clearance_threshold(r.step_over_height);
    int ok = 0;
    for (int n = 0; n < 20000; ++n) {
      const planner::FootPose f{rng.uniform(-0.1, 3.1), rng.uniform(-0.1, 2.1),
                                rng.uniform(-M_PI, M_PI)};
      const planner::Foothold a = with_layer->foothold(f, r), b = exact->foothold(f, r);
      ASSERT_EQ(a.ok, b.ok) << f.x << ", " << f.y << ", " << f.theta;
      ASSERT_EQ(a.z, b.z);
      const auto sole = planner::foot_corners(f, r.foot_length, r.foot_width);
      bool cells_free = std::all_of(sole.begin(), sole.end(), [&](const planner::Vec2& v) {
        return v.x >= 0 && v.y >= 0 && v.x <= occ.grid.width_m() && v.y <= occ.grid.height_m();
      });
      if (cells_free) {
        planner::for_each_covered_cell(occ.grid, sole, [&](std::uint32_t i, std::uint32_t j) {
          cells_free = cells_free && occ.at(i, j) == kOccFree;
          return true;
        });
      }
      ASSERT_EQ(b.ok, cells_free) << f.x << ", " << f.y << ", " << f.theta;
      ok += a.ok;
    }
    EXPECT_GT(ok, 5000) << "most poses stand in open floor";
  }
}

// The clearance layer (Terrain::clear_within) lets the planner skip its exact swing and legs
// tests: it must never call a disk clear that touches a cell above the limit or leaves the map,
// after local edits as after a build (and when an edit lowers the floor, which moves its
// threshold). And it must fire in open floor, or it saves nothing.
TEST(Terrain, ClearanceLayerNeverHidesAnObstacle) {
  for (const std::uint64_t seed : test::test_seeds({5})) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Prng rng(seed);
    HeightMap hm = HeightMap::filled(GridSpec{0, 0, 0.02, 100, 75}, 0.0f);
    auto add_box = [&](float height) {
      const double x = rng.uniform(0, 1.9), y = rng.uniform(0, 1.4);
      test::raise(hm, x, y, x + rng.uniform(0.02, 0.3), y + rng.uniform(0.02, 0.3), height);
    };
    for (int k = 0; k < 8; ++k) add_box(static_cast<float>(rng.uniform(0.02, 0.3)));
    hm.at(70, 20) = NAN;  // unknown: never passable
    auto made = planner::Terrain::create(std::nullopt, hm);
    ASSERT_TRUE(made.ok());
    planner::Terrain terrain = std::move(made.value());
    const double above = 0.1;
    terrain.set_clearance_threshold(above);
    auto cell_height = [&](std::uint32_t i, std::uint32_t j) {
      const float v = terrain.heights()->at(i, j);
      return std::isfinite(v) ? double(v) : INFINITY;
    };
    auto check = [&](const char* when) {
      const GridSpec& g = terrain.heights()->grid;
      double lowest = INFINITY;
      for (float v : terrain.heights()->height)
        if (std::isfinite(v)) lowest = std::min(lowest, double(v));
      int clear = 0;
      for (int n = 0; n < 4000; ++n) {
        const double x = rng.uniform(-0.1, 2.1), y = rng.uniform(-0.1, 1.6);
        const double r = rng.uniform(0.01, 0.5);
        const double limit = lowest + above + rng.uniform(0.0, 0.3);
        if (!terrain.clear_within(x, y, r, limit)) continue;
        ++clear;
        ASSERT_TRUE(x - r >= g.x0 && y - r >= g.y0 && x + r <= g.x0 + g.width_m() &&
                    y + r <= g.y0 + g.height_m())
            << when << ": a disk leaving the map called clear";
        const auto lo_i = std::uint32_t(std::max(0.0, (x - r - g.x0) / g.resolution - 1));
        const auto lo_j = std::uint32_t(std::max(0.0, (y - r - g.y0) / g.resolution - 1));
        for (std::uint32_t j = lo_j; j < g.height && g.y0 + j * g.resolution <= y + r; ++j) {
          for (std::uint32_t i = lo_i; i < g.width && g.x0 + i * g.resolution <= x + r; ++i) {
            // The disk's distance to the cell's square.
            const double cx = std::clamp(x, g.x0 + i * g.resolution, g.x0 + (i + 1) * g.resolution);
            const double cy = std::clamp(y, g.y0 + j * g.resolution, g.y0 + (j + 1) * g.resolution);
            if (std::hypot(x - cx, y - cy) > r) continue;
            ASSERT_LE(cell_height(i, j), limit)
                << when << ": disk at " << x << ", " << y << " radius " << r << " limit " << limit
                << " called clear over cell " << i << ", " << j;
          }
        }
      }
      EXPECT_GT(clear, 400) << when << ": the layer should find open floor";
    };
    check("after the build");
    // Local edits: a box raised, one cleared, and a pit that lowers the floor (the threshold
    // moves).
    for (int round = 0; round < 3; ++round) {
      const double x = rng.uniform(0.2, 1.6), y = rng.uniform(0.2, 1.1);
      const float value = round == 0 ? 0.25f : round == 1 ? 0.0f : -0.05f;
      test::raise(*terrain.mutable_heights(), x, y, x + 0.2, y + 0.15, value);
      const GridSpec& g = terrain.heights()->grid;
      terrain.refresh(std::uint32_t(x / g.resolution), std::uint32_t(y / g.resolution),
                      std::uint32_t((x + 0.2) / g.resolution) + 1,
                      std::uint32_t((y + 0.15) / g.resolution) + 1);
      check(round == 0   ? "after raising a box"
            : round == 1 ? "after clearing a box"
                         : "after a pit");
    }
  }
}

// The search takes its steps from a table of lattice offsets (FootstepPlanner::lattice_steps_):
// every step it takes must be one that step_valid (the general test, from the poses) accepts at
// the same cost, and every library step that step_valid accepts from a lattice stance must be
// among them (landings exactly between two lattice cells aside: the table rounds those one way).
TEST(Planner, LatticeStepsAgreeWithStepValid) {
  OccupancyGrid occ = test::free_room(2.0, 1.6, 0.02);
  test::mark(occ, 0.8, 0.5, 1.0, 0.9, kOccOccupied);
  test::mark(occ, 1.4, 0.0, 1.45, 0.6, kOccOccupied);
  test::Prng rng(13);
  for (const RobotModel& robot : {nao(), hrp2()}) {
    planner::PlannerOptions o;
    o.lattice_xy = 0.02;
    o.heading_bins = 24;
    FootstepPlanner p = make_planner(robot, occ, o);
    const double w = robot.stance_width, q = o.lattice_xy, bin = 2 * M_PI / o.heading_bins;
    ASSERT_TRUE(p.set_goal(planner::stance_at(1.7, 1.2, 0.0, Foot::Left, w)).ok());
    int taken = 0, accepted = 0;
    for (int k = 0; k < 400; ++k) {
      const Stance s =
          planner::stance_at(rng.uniform(0.2, 1.8), rng.uniform(0.2, 1.4), rng.uniform(-M_PI, M_PI),
                             k % 2 ? Foot::Left : Foot::Right, w);
      auto on = p.lattice_stance(s);
      if (!on.ok()) continue;
      const Foot swing = planner::other(on->support);
      const auto succ = p.successors(*on);
      for (const auto& [next, c] : succ) {
        double c2 = -1;
        ASSERT_TRUE(p.step_valid(*on, {swing, next.foot(swing), next.z(swing)}, &c2))
            << robot.name << ": a step the search takes that step_valid refuses";
        EXPECT_NEAR(c, c2, 1e-9) << robot.name;
        ++taken;
      }
      for (const StepDelta& step : robot.steps) {
        const planner::FootPose exact =
            planner::apply_step(on->foot(on->support), on->support, step);
        const double fx = exact.x / q, fy = exact.y / q, ft = exact.theta / bin;
        auto near_half = [](double v) {
          return std::abs(v - std::floor(v) - 0.5) < 1e-6;
        };
        if (near_half(fx) || near_half(fy) || near_half(ft)) continue;
        const planner::FootPose snapped{std::round(fx) * q, std::round(fy) * q,
                                        planner::wrap_angle(std::round(ft) * bin)};
        if (!p.step_valid(*on, {swing, snapped, 0.0})) continue;
        ++accepted;
        const bool found = std::any_of(succ.begin(), succ.end(), [&](const auto& e) {
          const planner::FootPose& f = e.first.foot(swing);
          return std::abs(f.x - snapped.x) < 1e-9 && std::abs(f.y - snapped.y) < 1e-9 &&
                 std::abs(planner::wrap_angle(f.theta - snapped.theta)) < 1e-9;
        });
        EXPECT_TRUE(found) << robot.name << ": step_valid accepts a library step the search drops";
      }
    }
    EXPECT_GT(taken, 1500) << robot.name;
    EXPECT_GT(accepted, 1500) << robot.name;
  }
}

TEST(Planner, RealMapQuery) {
  const std::filesystem::path pgm =
      std::filesystem::path(STEPMAP_SHARED_DATA) / "maps/willow-garage/willow-full.pgm";
  if (!std::filesystem::exists(pgm)) {
    if (std::getenv("CI")) FAIL() << "shared data missing in CI: " << pgm;
    GTEST_SKIP() << "SKIPPED: " << pgm
                 << " not present (shared data is not part of a user's clone)";
  }
  const std::filesystem::path yaml =
      std::filesystem::path(STEPMAP_SHARED_DATA) / "maps/willow-garage/willow-full.yaml";
  auto occ = read_occupancy_map(yaml.string());
  ASSERT_TRUE(occ.ok()) << occ.message();
  EXPECT_EQ(occ->grid.width, 584u);
  EXPECT_EQ(occ->grid.height, 526u);
  planner::PlannerOptions o;
  o.epsilon = 3.0;
  o.max_states = 400000;
  FootstepPlanner p = make_planner(hrp2(), *occ, o);
  ASSERT_TRUE(p.set_goal(planner::stance_at(24.95, 9.55, 3.14, Foot::Left, 0.19)).ok());
  const PlanResult r = p.plan(planner::stance_at(33.85, 9.75, 3.14, Foot::Left, 0.19));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_EQ(independent_check(r, p.robot(), {&*occ, nullptr, false}), "");
}

TEST(MapFiles, OccupancyAndHeightRoundTrip) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("stepmap-maps-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  OccupancyGrid occ = test::free_room(1.0, 0.5, 0.05);
  occ.grid.x0 = -0.5;
  test::mark(occ, -0.1, 0.0, 0.1, 0.1, kOccOccupied);
  occ.at(0, 9) = kOccUnknown;
  ASSERT_TRUE(write_occupancy_map((dir / "m.yaml").string(), occ).ok());
  auto back = read_occupancy_map((dir / "m.yaml").string());
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->cells, occ.cells);
  EXPECT_DOUBLE_EQ(back->grid.x0, -0.5);

  HeightMap hm = HeightMap::filled(GridSpec{1, 2, 0.1, 7, 5}, 0.25f);
  hm.at(6, 4) = NAN;
  hm.at(0, 0) = -0.5f;
  ASSERT_TRUE(write_height_map((dir / "h.yaml").string(), hm).ok());
  auto hb = read_height_map((dir / "h.yaml").string());
  ASSERT_TRUE(hb.ok()) << hb.message();
  EXPECT_EQ(hb->grid.width, 7u);
  EXPECT_FLOAT_EQ(hb->at(0, 0), -0.5f);
  EXPECT_TRUE(std::isnan(hb->at(6, 4)));
  EXPECT_FLOAT_EQ(hb->at(3, 2), 0.25f);

  // Bad files: missing field, missing image, garbage.
  { std::ofstream(dir / "bad.yaml") << "image: m.pgm\norigin: [0, 0, 0]\n"; }
  auto missing = read_occupancy_map((dir / "bad.yaml").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("resolution"), std::string::npos);
  { std::ofstream(dir / "noimg.yaml") << "image: none.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"; }
  EXPECT_FALSE(read_occupancy_map((dir / "noimg.yaml").string()).ok());
  { std::ofstream(dir / "junk.yaml") << "{{{ not yaml"; }
  EXPECT_FALSE(read_occupancy_map((dir / "junk.yaml").string()).ok());
  EXPECT_FALSE(read_height_map((dir / "junk.yaml").string()).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
