// The planner's search as the footstep planner runs it: optimal at epsilon 1 against an exhaustive
// Dijkstra, the proven bound, the early stop, anytime, the deadline, the budget, the tables and
// their growth, and a query on a real map.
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
#include "stepmap/tests/test_data.h"

namespace stepmap {
namespace {

using namespace planner_test;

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
// the least g + h left on OPEN, among the improvements it dropped, or the incumbent:
// planner/weighted_astar.h, after ARA*). Against the exhaustive search, from random starts round a
// wall, it must hold, and it must be inside epsilon somewhere, or it proves nothing epsilon did
// not.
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
// the stop spends at most a third of the classic search's expansions.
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

TEST(Planner, RealMapQuery) {
  STEPMAP_REQUIRE_TEST_FILE(yaml, "maps/willow-garage/willow-full.yaml");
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

}  // namespace
}  // namespace stepmap
