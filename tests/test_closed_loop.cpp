// The closed loop (loop/) over hand-made perception, goal and stepper, with no simulator and no
// device: the loop's bookkeeping (replans, refused frames, no plan, margins, errors) and the
// planner's view of the maps.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "prng.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/loop/planner_view.h"

namespace stepmap {
namespace {

RobotModel nao() {
  auto robot = load_robot("nao");
  EXPECT_TRUE(robot.ok()) << robot.message();
  return *robot;
}

// A free floor with an optional wall across x = 0.40..0.44 (a gap |y| < gap/2 when gap > 0).
OccupancyGrid floor_map(bool wall, double gap) {
  auto grid = grid_from_extent(-0.2, -0.36, 1.2, 0.72, 0.02);
  EXPECT_TRUE(grid.ok());
  OccupancyGrid map = OccupancyGrid::filled(*grid, kOccFree);
  for (std::uint32_t j = 0; wall && j < grid->height; ++j) {
    const double y = grid->y0 + (j + 0.5) * grid->resolution;
    if (std::abs(y) < gap / 2) continue;
    for (std::uint32_t i = 0; i < grid->width; ++i) {
      const double x = grid->x0 + (i + 0.5) * grid->resolution;
      if (x >= 0.40 && x <= 0.44) map.cells[grid->index(i, j)] = kOccOccupied;
    }
  }
  return map;
}

// The robot as the world knows it: where the stepper put its feet.
struct World {
  planner::Stance stance;
  OccupancyGrid map;
  const HeightMap* heights = nullptr;
  std::uint32_t refuse_at = ~0u, fail_at = ~0u;
};

class WorldPerception final : public loop::Perception {
 public:
  explicit WorldPerception(World& w) : w_(w) {}
  Result<loop::Percept> perceive(const loop::Tick& tick) override {
    if (tick.k == w_.fail_at) return make_error("the sensor failed");
    loop::Percept p;
    if (tick.k == w_.refuse_at) {
      p.refused = "no markers";
      return p;
    }
    p.stance = w_.stance;
    p.occupancy = &w_.map;
    p.heights = w_.heights;
    return p;
  }

 private:
  World& w_;
};

class FixedGoal final : public loop::GoalPolicy {
 public:
  explicit FixedGoal(planner::Stance goal) : goal_(goal) {}
  Decision update(const loop::Tick&, const loop::Percept&, const OccupancyGrid&,
                  planner::FootstepPlanner& planner) override {
    if (set_) return {true, false, {}};
    set_ = planner.set_goal(goal_).ok();
    return {set_, set_, {}};
  }
  planner::Stance goal_;
  bool set_ = false;
};

class ExactStepper final : public loop::Stepper {
 public:
  ExactStepper(World& w, double cycle) : w_(w), cycle_(cycle) {}
  Result<loop::Landing> take(const loop::Tick& tick, const planner::Footstep& next) override {
    planner::take_step(w_.stance, next);
    return loop::Landing{next.foot == planner::Foot::Left, next.pose.x, next.pose.y,
                         next.pose.theta, tick.now + cycle_};
  }

 private:
  World& w_;
  double cycle_;
};

struct CountingObserver final : public loop::LoopObserver {
  std::size_t frames = 0, decisions = 0, no_plans = 0, firsts = 0, steps = 0;
  void before_frame(const loop::Tick&) override { ++frames; }
  void decided(const loop::Tick&, const loop::Percept&, const planner::FootstepPlanner&,
               const std::vector<planner::Footstep>&, bool) override {
    ++decisions;
  }
  void no_plan(const loop::Tick&, const loop::Percept&, const std::string&, const OccupancyGrid&,
               const HeightMap&, bool first) override {
    ++no_plans;
    firsts += first ? 1 : 0;
  }
  void stepped(const loop::Tick&, const loop::Percept&, const loop::Landing&,
               const planner::PlanResult&) override {
    ++steps;
  }
};

struct LoopRun {
  RobotModel robot = nao();
  World world;
  loop::LoopSettings settings;
  planner::Stance goal;
  CountingObserver observer;
  Result<loop::RunLog> log = loop::RunLog::open("");

  explicit LoopRun(OccupancyGrid map) {
    world.map = std::move(map);
    world.stance = planner::stance_at(0, 0, 0, planner::Foot::Left, robot.stance_width);
    goal = planner::stance_at(0.8, 0, 0, planner::Foot::Left, robot.stance_width);
    settings.max_steps = 80;
    settings.step_cycle_s = robot.step_cycle_s;
    settings.planner = loop::replanning_options(robot, 2.0, 20000);
    settings.view.unknown_is_free = false;
    settings.view.margins = {0.02};
  }
  Status go() {
    WorldPerception perception(world);
    FixedGoal goal_policy(goal);
    ExactStepper stepper(world, robot.step_cycle_s);
    return loop::run_closed_loop(settings, robot, perception, goal_policy, stepper, observer, *log);
  }
};

double to_goal(const planner::Stance& s, const planner::Stance& g) {
  return std::hypot(0.5 * (s.left.x + s.right.x) - 0.5 * (g.left.x + g.right.x),
                    0.5 * (s.left.y + s.right.y) - 0.5 * (g.left.y + g.right.y));
}

TEST(ClosedLoop, WalksToTheGoalReplanningAtEveryStanceChange) {
  LoopRun run(floor_map(false, 0));
  ASSERT_TRUE(run.go().ok());
  const loop::LoopTotals& t = run.log->totals;
  EXPECT_TRUE(t.reached) << t.stop_reason;
  // Where the stepper left the feet, not what the loop believes: within the planner's goal
  // tolerance of the goal stance.
  EXPECT_LT(to_goal(run.world.stance, run.goal), 0.05 + 1e-9);
  EXPECT_GE(t.steps, 8u);  // 0.8 m in NAO steps of at most 8 cm
  EXPECT_EQ(t.frames, t.steps + 1);
  EXPECT_GE(t.replans, t.steps);
  EXPECT_GE(t.reused, t.replans / 2);
  EXPECT_EQ(t.refused, 0u);
  EXPECT_EQ(run.observer.steps, t.steps);
  EXPECT_EQ(run.log->entries.size(), t.frames);
  EXPECT_TRUE(run.log->entries.back().value("at_goal", false));
  // No truth here: no clearance, and no collision counted.
  EXPECT_FALSE(run.log->entries.front()["step"].contains("clearance_m"));
  EXPECT_EQ(t.collisions, 0u);
}

TEST(ClosedLoop, ARefusedFrameStandsACycleAndLooksAgain) {
  LoopRun run(floor_map(false, 0));
  run.world.refuse_at = 2;
  ASSERT_TRUE(run.go().ok());
  const loop::LoopTotals& t = run.log->totals;
  EXPECT_TRUE(t.reached);
  EXPECT_EQ(t.refused, 1u);
  const nlohmann::json& refused = run.log->entries.at(2);
  EXPECT_EQ(refused["refused"], "no markers");
  EXPECT_FALSE(refused.contains("plan"));
  EXPECT_NEAR(run.log->entries.at(3)["t"].get<double>() - refused["t"].get<double>(),
              run.robot.step_cycle_s, 1e-9);
}

TEST(ClosedLoop, APerceptionFailureStopsTheLoopWithItsError) {
  LoopRun run(floor_map(false, 0));
  run.world.fail_at = 3;
  const Status s = run.go();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("the sensor failed"), std::string::npos);
  EXPECT_EQ(run.log->entries.size(), 3u);
  EXPECT_EQ(run.log->totals.steps, 3u);
}

TEST(ClosedLoop, WalledInItStopsAfterTheCyclesWithoutAPlan) {
  LoopRun run(floor_map(true, 0));
  ASSERT_TRUE(run.go().ok());
  const loop::LoopTotals& t = run.log->totals;
  EXPECT_FALSE(t.reached);
  EXPECT_EQ(t.steps, 0u);
  EXPECT_EQ(t.no_plan, run.settings.max_no_plan + 1);
  EXPECT_NE(t.stop_reason.find("no plan"), std::string::npos);
  EXPECT_EQ(run.observer.no_plans, t.no_plan);
  EXPECT_EQ(run.observer.firsts, 1u);
}

TEST(ClosedLoop, BoxedInByTheMarginItStepsOutOnASmallerOne) {
  // A 0.4 m gap: closed by a 0.25 m margin, open at 2 cm.
  LoopRun closed(floor_map(true, 0.4));
  closed.settings.view.margins = {0.25};
  ASSERT_TRUE(closed.go().ok());
  EXPECT_FALSE(closed.log->totals.reached);
  EXPECT_EQ(closed.log->totals.steps, 0u);

  LoopRun relaxed(floor_map(true, 0.4));
  relaxed.settings.view.margins = {0.25, 0.02};
  ASSERT_TRUE(relaxed.go().ok());
  const loop::LoopTotals& t = relaxed.log->totals;
  EXPECT_TRUE(t.reached) << t.stop_reason;
  EXPECT_GE(t.relaxed, 1u);
  EXPECT_EQ(relaxed.log->entries.front()["margin_m"].get<double>(), 0.02);
}

TEST(ClosedLoop, TheStepLimitStopsBeforePlanning) {
  LoopRun run(floor_map(false, 0));
  run.settings.max_steps = 3;
  ASSERT_TRUE(run.go().ok());
  const loop::LoopTotals& t = run.log->totals;
  EXPECT_FALSE(t.reached);
  EXPECT_EQ(t.steps, 3u);
  EXPECT_EQ(t.replans, 3u);
  EXPECT_NE(t.stop_reason.find("step limit (3)"), std::string::npos);
  EXPECT_FALSE(run.log->entries.back().contains("plan"));
}

TEST(ClosedLoop, TheCsvHasOneRowPerStepAndTheJsonIsWrittenWhole) {
  const auto dir = std::filesystem::temp_directory_path() / "stepmap_closed_loop_log";
  std::filesystem::create_directories(dir);
  LoopRun run(floor_map(false, 0));
  run.log = loop::RunLog::open((dir / "footsteps.csv").string());
  ASSERT_TRUE(run.log.ok());
  ASSERT_TRUE(run.go().ok());
  ASSERT_TRUE(run.log->write_json((dir / "run.json").string(), {{"reached", true}}).ok());
  std::ifstream csv(dir / "footsteps.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, run.log->totals.steps + 1);  // and the header
  std::ifstream json(dir / "run.json");
  const nlohmann::json j = nlohmann::json::parse(json);
  EXPECT_EQ(j["log"].size(), run.log->entries.size());
  EXPECT_FALSE(std::filesystem::exists(dir / "run.json.partial"));
  EXPECT_FALSE(run.log->write_json((dir / "no" / "run.json").string(), {}).ok());
  std::filesystem::remove_all(dir);
}

TEST(PlannerView, UnseenTallAndTheRobotsOwnSoles) {
  const RobotModel robot = nao();
  const planner::PlannerOptions options = loop::replanning_options(robot, 2.0);
  auto grid = grid_from_extent(-0.5, -0.5, 1.0, 1.0, 0.02);
  ASSERT_TRUE(grid.ok());
  OccupancyGrid occupancy = OccupancyGrid::filled(*grid, kOccUnknown);
  HeightMap heights = HeightMap::filled(*grid, std::nanf(""));
  const std::size_t tall = grid->index(40, 40), low = grid->index(10, 40);
  heights.height[tall] = 0.30f;
  heights.height[low] = 0.01f;
  // Something seen where the robot stands (a leg, or an obstacle moved next to it).
  const std::size_t under_sole = grid->index(25, 27);
  occupancy.cells[under_sole] = kOccOccupied;
  heights.height[under_sole] = 0.2f;
  const planner::Stance s = planner::stance_at(0, 0, 0, planner::Foot::Left, robot.stance_width);
  const loop::Soles soles{{s.left, s.right}, {0.005, 0.005}};
  const OccupancyGrid occupancy_before = occupancy;

  loop::PlannerViewSettings settings;
  settings.tall_m = robot.max_step_up;
  OccupancyGrid view;
  HeightMap view_heights;
  ASSERT_TRUE(loop::make_planner_view(settings, robot, options, occupancy, &heights, soles, 0.0,
                                      view, view_heights)
                  .ok());
  EXPECT_EQ(occupancy.cells, occupancy_before.cells);  // the maps are never changed
  EXPECT_EQ(view.cells[grid->index(5, 5)], kOccFree);  // unseen: open floor
  EXPECT_EQ(view_heights.height[grid->index(5, 5)], 0.0f);
  EXPECT_EQ(view.cells[tall], kOccOccupied);
  EXPECT_EQ(view.cells[low], kOccFree);
  EXPECT_EQ(view.cells[under_sole], kOccFree);
  EXPECT_FLOAT_EQ(view_heights.height[under_sole], 0.005f);

  // A margin grows the tall cell; unseen kept unknown when the set-up says so.
  settings.unknown_is_free = false;
  ASSERT_TRUE(loop::make_planner_view(settings, robot, options, occupancy, &heights, soles, 0.05,
                                      view, view_heights)
                  .ok());
  EXPECT_EQ(view.cells[grid->index(5, 5)], kOccUnknown);
  EXPECT_EQ(view.cells[grid->index(42, 40)], kOccOccupied);
  EXPECT_EQ(view.cells[grid->index(40, 42)], kOccOccupied);
  EXPECT_EQ(view.cells[under_sole], kOccFree);

  // Without heights: no height layer, and tall is not looked at.
  ASSERT_TRUE(loop::make_planner_view(settings, robot, options, occupancy, nullptr, soles, 0.0,
                                      view, view_heights)
                  .ok());
  EXPECT_TRUE(view_heights.height.empty());
  EXPECT_EQ(view.cells[tall], kOccUnknown);

  // A height map on another grid is refused, and the view left as it was.
  const OccupancyGrid before = view;
  auto other = grid_from_extent(-0.5, -0.5, 1.0, 1.0, 0.04);
  ASSERT_TRUE(other.ok());
  const HeightMap coarse = HeightMap::filled(*other, 0.0f);
  EXPECT_FALSE(loop::make_planner_view(settings, robot, options, occupancy, &coarse, soles, 0.0,
                                       view, view_heights)
                   .ok());
  EXPECT_EQ(view.cells, before.cells);
}

// A goal policy that cannot plan to the perceived goal for its first two stance changes.
class LateGoal final : public loop::GoalPolicy {
 public:
  explicit LateGoal(planner::Stance goal) : goal_(goal) {}
  Decision update(const loop::Tick& tick, const loop::Percept&, const OccupancyGrid&,
                  planner::FootstepPlanner& planner) override {
    if (tick.k < 2) return {false, false, "the goal's foothold is not flat enough"};
    if (set_) return {true, false, {}};
    set_ = planner.set_goal(goal_).ok();
    return {set_, set_, {}};
  }
  planner::Stance goal_;
  bool set_ = false;
};

// What a run says about itself for looking into it: the goals refused, the partial plans, and
// the step between the map's floor under the robot's own soles and the legs' heights.
TEST(ClosedLoop, TheLogCountsRefusedGoalsPartialPlansAndTheStepUnderTheSoles) {
  LoopRun run(floor_map(true, 0.3));  // a wall with a gap: more than the budget to get round
  const HeightMap floor = HeightMap::filled(run.world.map.grid, 0.004f);  // 4 mm above the legs
  run.world.heights = &floor;
  run.settings.planner.max_expansions = 5;  // too few to reach the goal in one search
  WorldPerception perception(run.world);
  LateGoal goal(run.goal);
  ExactStepper stepper(run.world, run.robot.step_cycle_s);
  ASSERT_TRUE(loop::run_closed_loop(run.settings, run.robot, perception, goal, stepper,
                                    run.observer, *run.log)
                  .ok());
  const loop::LoopTotals& t = run.log->totals;
  EXPECT_EQ(t.goal_refused, 2u);
  EXPECT_EQ(run.log->entries[0].value("goal_refused", ""),
            "the goal's foothold is not flat enough");
  EXPECT_GT(t.partial, 0u) << run.log->entries.dump();
  EXPECT_NEAR(t.max_sole_step, 0.004, 1e-6);
  ASSERT_TRUE(run.log->entries[0].contains("sole_step_mm"));
  EXPECT_NEAR(run.log->entries[0]["sole_step_mm"][0].get<double>(), 4.0, 1e-3);
}

// The cells of two terrains, every layer the planner reads, bit for bit.
void expect_same_terrain(const planner::Terrain& a, const planner::Terrain& b, int frame) {
  ASSERT_TRUE(a.occupancy() && b.occupancy());
  EXPECT_EQ(a.occupancy()->cells, b.occupancy()->cells) << "frame " << frame;
  ASSERT_EQ(a.heights() != nullptr, b.heights() != nullptr);
  if (a.heights()) {
    EXPECT_EQ(0, std::memcmp(a.heights()->height.data(), b.heights()->height.data(),
                             a.heights()->height.size() * sizeof(float)))
        << "frame " << frame;
  }
  const GridSpec& g = a.primary_grid();
  std::size_t standable = 0, obstacle = 0;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      standable += a.standable_cell(i, j) != b.standable_cell(i, j);
      obstacle += std::bit_cast<std::uint64_t>(a.obstacle_height_cell(i, j)) !=
                  std::bit_cast<std::uint64_t>(b.obstacle_height_cell(i, j));
    }
  }
  EXPECT_EQ(standable, 0u) << "frame " << frame;
  EXPECT_EQ(obstacle, 0u) << "frame " << frame;
}

// The kept view, redone only where each frame changed the maps or the soles moved, and the
// planner's terrain fed only those boxes, equal the view made whole and the terrain made from it,
// over frames that add, move and remove obstacles, see unseen floor, lose heights and step, with
// the margins taken in changing orders.
void kept_view_equals_the_view_made_whole(bool with_heights, bool unknown_is_free) {
  const RobotModel robot = nao();
  const planner::PlannerOptions options = loop::replanning_options(robot, 2.0, 500);
  auto grid = grid_from_extent(-0.6, -0.6, 1.2, 1.2, 0.02);
  ASSERT_TRUE(grid.ok());
  OccupancyGrid occupancy = OccupancyGrid::filled(*grid, kOccUnknown);
  HeightMap heights = HeightMap::filled(*grid, std::nanf(""));
  loop::PlannerViewSettings settings;
  settings.unknown_is_free = unknown_is_free;
  settings.tall_m = robot.max_step_up;
  settings.margins = {0.06, 0.03, 0.0};
  settings.flat_obstacles = true;
  loop::PlannerView view(settings, robot, options);
  std::optional<planner::FootstepPlanner> planner;
  std::optional<loop::PlannerView::Taken> last;
  test::Prng rng(7);
  planner::Stance stance = planner::stance_at(-0.3, 0, 0, planner::Foot::Left, robot.stance_width);
  for (int frame = 0; frame < 60; ++frame) {
    // The sensors see a patch of floor, with a box in it now and then, or lose a patch's heights.
    const std::uint32_t pi = rng.below(grid->width - 8), pj = rng.below(grid->height - 8);
    const std::uint32_t kind = rng.below(4);
    for (std::uint32_t j = pj; j < pj + 8; ++j) {
      for (std::uint32_t i = pi; i < pi + 8; ++i) {
        const std::size_t c = grid->index(i, j);
        const bool box = kind == 0 && i > pi + 2 && j > pj + 2 && i < pi + 6 && j < pj + 6;
        occupancy.cells[c] = box ? kOccOccupied : kOccFree;
        heights.height[c] = kind == 1 ? std::nanf("") : box ? 0.3f : 0.01f * rng.below(3);
      }
    }
    if (rng.below(3) == 0) {  // a step: the soles move
      stance = planner::stance_at(-0.3 + 0.02 * frame, 0.01 * rng.below(5), 0.05 * rng.below(3),
                                  planner::Foot::Left, robot.stance_width);
    }
    const loop::Soles soles{{stance.left, stance.right}, {0.002, 0.004}};
    const HeightMap* h = with_heights ? &heights : nullptr;
    ASSERT_TRUE(view.update(occupancy, h, soles).ok());
    std::vector<std::size_t> margins{0};
    if (frame % 4 == 1) margins = {0, 1, 2};
    if (frame % 7 == 3) margins = {2, 0};
    for (std::size_t m : margins) {
      const loop::PlannerView::Taken taken = view.take(m);
      OccupancyGrid whole;
      HeightMap whole_heights;
      ASSERT_TRUE(loop::make_planner_view(settings, robot, options, occupancy, h, soles,
                                          settings.margins[m], whole, whole_heights)
                      .ok());
      ASSERT_EQ(taken.occupancy->cells, whole.cells) << "frame " << frame << " margin " << m;
      ASSERT_EQ(taken.heights != nullptr, with_heights);
      if (with_heights) {
        ASSERT_EQ(0, std::memcmp(taken.heights->height.data(), whole_heights.height.data(),
                                 whole_heights.height.size() * sizeof(float)))
            << "frame " << frame << " margin " << m;
      }
      // Nothing changed outside the box since the view last taken.
      if (last) {
        for (std::uint32_t j = 0; j < grid->height; ++j) {
          for (std::uint32_t i = 0; i < grid->width; ++i) {
            const bool inside = !taken.changed.empty() && i >= taken.changed.i0 &&
                                i <= taken.changed.i1 && j >= taken.changed.j0 &&
                                j <= taken.changed.j1;
            if (inside) continue;
            ASSERT_EQ(taken.occupancy->cells[grid->index(i, j)],
                      last->occupancy->cells[grid->index(i, j)]);
          }
        }
      }
      last = loop::PlannerView::Taken{taken.occupancy, taken.heights, taken.changed};
      // The planner's terrain, fed the boxes, against one made from the whole view.
      auto rebuilt = planner::Terrain::create(
          whole, with_heights ? std::optional<HeightMap>(whole_heights) : std::nullopt, true);
      ASSERT_TRUE(rebuilt.ok());
      if (!planner) {
        auto made = planner::FootstepPlanner::create(robot, std::move(*rebuilt), options);
        ASSERT_TRUE(made.ok()) << made.message();
        planner.emplace(std::move(*made));
        continue;
      }
      ASSERT_TRUE(planner->update_maps(taken.occupancy, taken.heights, taken.changed).ok());
      expect_same_terrain(planner->terrain(), *rebuilt, frame);
    }
  }
}

TEST(PlannerView, KeptViewAndTerrainFedByChangedBoxesEqualThemMadeWhole) {
  kept_view_equals_the_view_made_whole(true, true);
  kept_view_equals_the_view_made_whole(true, false);
  kept_view_equals_the_view_made_whole(false, true);
}

TEST(PlannerView, RefusesMapsOnAnotherGridAndKeepsItsView) {
  const RobotModel robot = nao();
  const planner::PlannerOptions options = loop::replanning_options(robot, 2.0);
  auto grid = grid_from_extent(-0.5, -0.5, 1.0, 1.0, 0.02);
  auto other = grid_from_extent(-0.5, -0.5, 1.0, 1.0, 0.04);
  ASSERT_TRUE(grid.ok() && other.ok());
  const planner::Stance s = planner::stance_at(0, 0, 0, planner::Foot::Left, robot.stance_width);
  const loop::Soles soles{{s.left, s.right}, {0, 0}};
  loop::PlannerView view({}, robot, options);
  OccupancyGrid occupancy = OccupancyGrid::filled(*grid, kOccFree);
  occupancy.cells[grid->index(5, 5)] = kOccOccupied;
  ASSERT_TRUE(view.update(occupancy, nullptr, soles).ok());
  const std::vector<std::int8_t> before = view.take(0).occupancy->cells;
  const HeightMap coarse = HeightMap::filled(*other, 0.0f);
  EXPECT_FALSE(view.update(occupancy, &coarse, soles).ok());  // heights on another grid
  const HeightMap fine = HeightMap::filled(*grid, 0.0f);
  EXPECT_FALSE(view.update(occupancy, &fine, soles).ok());  // a height map come late
  EXPECT_FALSE(view.update(OccupancyGrid::filled(*other, kOccFree), nullptr, soles).ok());
  const loop::PlannerView::Taken kept = view.take(0);
  EXPECT_EQ(kept.occupancy->cells, before);
  EXPECT_TRUE(kept.changed.empty());
}

// A goal policy that moves the goal mid-run and drops the plan: the loop replans from scratch
// and still walks to the new goal; a stepper that fails stops the run with its error.
class MovingGoal final : public loop::GoalPolicy {
 public:
  MovingGoal(planner::Stance first, planner::Stance second) : first_(first), second_(second) {}
  Decision update(const loop::Tick& tick, const loop::Percept&, const OccupancyGrid&,
                  planner::FootstepPlanner& planner) override {
    if (tick.k == 0) return {planner.set_goal(first_).ok(), true, {}};
    if (tick.k == 4) {
      moved_with_plan = tick.previous != nullptr;
      return {planner.set_goal(second_).ok(), true, {}};
    }
    return {true, false, {}};
  }
  planner::Stance first_, second_;
  bool moved_with_plan = false;
};

TEST(ClosedLoop, AGoalThatMovesAndDropsThePlanIsStillReached) {
  LoopRun run(floor_map(false, 0));
  const planner::Stance second =
      planner::stance_at(0.5, 0.2, 0.5, planner::Foot::Left, run.robot.stance_width);
  WorldPerception perception(run.world);
  MovingGoal goal(run.goal, second);
  ExactStepper stepper(run.world, run.robot.step_cycle_s);
  ASSERT_TRUE(loop::run_closed_loop(run.settings, run.robot, perception, goal, stepper,
                                    run.observer, *run.log)
                  .ok());
  EXPECT_TRUE(goal.moved_with_plan);
  EXPECT_TRUE(run.log->totals.reached);
  EXPECT_LT(to_goal(run.world.stance, second), 0.05 + 1e-9);
  // The cycle after the move planned from scratch: nothing of the old plan reused.
  EXPECT_EQ(run.log->entries.at(4)["plan"]["reused_steps"].get<int>(), 0);
}

class FailingStepper final : public loop::Stepper {
 public:
  Result<loop::Landing> take(const loop::Tick&, const planner::Footstep&) override {
    return make_error("the walking controller fell over");
  }
};

TEST(ClosedLoop, AStepperErrorStopsTheRunWithIt) {
  LoopRun run(floor_map(false, 0));
  WorldPerception perception(run.world);
  FixedGoal goal(run.goal);
  FailingStepper stepper;
  const Status s = loop::run_closed_loop(run.settings, run.robot, perception, goal, stepper,
                                         run.observer, *run.log);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("fell over"), std::string::npos);
  EXPECT_EQ(run.log->totals.steps, 0u);
}

}  // namespace
}  // namespace stepmap
