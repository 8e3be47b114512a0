// The planner's replanning and joystick: reusing, repairing and rejoining the previous plan after
// obstacle and goal moves, map updates, and the joystick step.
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
// a fresh plan (docs/PERFORMANCE.md, "the early stop", compares their expansions).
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

}  // namespace
}  // namespace stepmap
