// The planner's lattice, steps and terrain: the robot presets, the sole geometry, step validity
// over occupancy and heights, the closing steps, footholds and the clearance layer, the map files.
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
