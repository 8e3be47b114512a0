// The planner's heuristic: the free-space table, the distance field and the heading field, each a
// proven lower bound, consistent, and equal to a rebuild after incremental updates.
#include "planner_oracles.h"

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

#include "planner_maps.h"
#include "prng.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/planner.h"

namespace stepmap {
namespace {

using namespace planner_test;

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

}  // namespace
}  // namespace stepmap
