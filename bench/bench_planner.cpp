// planner/plan/<map>/<mode> and planner/replan/<case>/<reuse|scratch>: footstep planning on the
// CPU. items_per_second = expansions per second. Counters: steps, cost, bound, and
// deadline_overruns (calls that ran past their deadline by more than 1 ms).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/free_space_cost.h"
#include "stepmap/planner/planner.h"
#include "stepmap/tests/planner_maps.h"

namespace stepmap::bench {

namespace {

using planner::Foot;

struct Query {
  std::optional<OccupancyGrid> occupancy;
  std::optional<HeightMap> heights;
  planner::Stance start, goal;
  std::string skip;  // why the query cannot run
};

Query make_query(const std::string& map) {
  Query q;
  const double w = 0.19;
  if (map == "lab") {  // the paper's 4 m x 4 m room, across it, with two boxes
    q.occupancy = test::lab_room();
    q.start = planner::stance_at(0.5, 0.5, M_PI / 4, Foot::Left, w);
    q.goal = planner::stance_at(3.5, 3.5, M_PI / 4, Foot::Left, w);
  } else if (map == "cluttered") {  // narrow passages between walls
    q.occupancy = test::free_room(4.0, 3.0, 0.01);
    test::mark(*q.occupancy, 1.0, 0.0, 1.1, 2.2, kOccOccupied);
    test::mark(*q.occupancy, 2.0, 0.8, 2.1, 3.0, kOccOccupied);
    test::mark(*q.occupancy, 3.0, 0.0, 3.1, 2.2, kOccOccupied);
    q.start = planner::stance_at(0.4, 0.5, 0, Foot::Left, w);
    q.goal = planner::stance_at(3.6, 0.5, 0, Foot::Left, w);
  } else if (map == "stairs") {  // three 8 cm steps up, 40 cm deep
    HeightMap hm = HeightMap::filled(GridSpec{0, 0, 0.01, 400, 150}, 0.0f);
    for (std::uint32_t j = 0; j < hm.grid.height; ++j) {
      for (std::uint32_t i = 0; i < hm.grid.width; ++i) {
        const double x = hm.grid.cell_centre_x(i);
        hm.at(i, j) =
            static_cast<float>(0.08 * std::clamp(std::floor((x - 1.2) / 0.4) + 1, 0.0, 3.0));
      }
    }
    q.heights = std::move(hm);
    q.start = planner::stance_at(0.4, 0.75, 0, Foot::Left, w);
    q.goal = planner::stance_at(3.0, 0.75, 0, Foot::Left, w);
  } else if (map == "real") {
    const std::filesystem::path yaml =
        std::filesystem::path(STEPMAP_TEST_DATA) / "maps/willow-garage/willow-full.yaml";
    auto m = read_occupancy_map(yaml.string());
    if (!m) {
      q.skip = "real map unavailable: " + m.message();
      return q;
    }
    q.occupancy = std::move(m.value());
    q.start = planner::stance_at(33.85, 9.75, 3.14, Foot::Left, w);
    q.goal = planner::stance_at(24.95, 9.55, 3.14, Foot::Left, w);
  }
  return q;
}

std::optional<planner::FootstepPlanner> make_planner(benchmark::State& state, const Query& q,
                                                     const planner::PlannerOptions& o) {
  if (!q.skip.empty()) {
    state.SkipWithError(q.skip.c_str());
    return std::nullopt;
  }
  auto terrain = planner::Terrain::create(q.occupancy, q.heights);
  auto p =
      planner::FootstepPlanner::create(robot_preset("hrp2").value(), std::move(terrain.value()), o);
  if (!p || !p->set_goal(q.goal).ok()) {
    state.SkipWithError("planner set-up failed");
    return std::nullopt;
  }
  return std::move(p.value());
}

planner::PlannerOptions mode_options(const std::string& mode) {
  planner::PlannerOptions o;
  o.deadline_s = 2.0;
  if (mode == "eps3") o.epsilon = 3.0;
  if (mode == "eps1.5") o.epsilon = 1.5;
  // With the free-space cost table in the heuristic (a proven bound, so the bound is epsilon).
  if (mode == "table-eps1" || mode == "table-eps1.5") {
    o.free_space_heuristic = true;
    o.epsilon = mode == "table-eps1" ? 1.0 : 1.5;
  }
  // What `stepmap demo` plans with: the table, epsilon 1.5, a 2 cm lattice and 15 degree headings
  // (HRP-2's turns are 15 and 30 degrees), the distance field on 4 cm cells, the step cycle's
  // deadline.
  if (mode == "loop" || mode == "loop-eps1") {
    o.free_space_heuristic = true;
    o.epsilon = mode == "loop" ? 1.5 : 1.0;
    o.lattice_xy = 0.02;
    o.heading_bins = 24;
    o.deadline_s = mode == "loop" ? 0.8 : 2.0;
    o.repair_expansions = 0;  // as the closed loop sets it
    o.field_cell = 0.04;      // two lattice spacings, as the closed loop sets it
  }
  // With the heading field (planner/heading_field.h, 4 cm blocks) added: at epsilon 3 on the
  // default lattice, and in the loop's options.
  if (mode == "heading-eps3") {
    o.epsilon = 3.0;
    o.heading_heuristic = true;
  }
  if (mode == "heading-loop" || mode == "heading-loop-eps1") {
    o.free_space_heuristic = true;
    o.heading_heuristic = true;
    o.epsilon = mode == "heading-loop" ? 1.5 : 1.0;
    o.lattice_xy = 0.02;
    o.heading_bins = 24;
    o.deadline_s = mode == "heading-loop" ? 0.8 : 2.0;
    o.repair_expansions = 0;
    o.field_cell = 0.04;
  }
  if (mode == "anytime") {
    o.epsilon = 3.0;
    o.anytime = true;
    o.deadline_s = 0.8;  // one HRP-2 step cycle
  }
  return o;
}

void plan_bench(benchmark::State& state, std::string map, std::string mode) {
  const Query q = make_query(map);
  auto p = make_planner(state, q, mode_options(mode));
  if (!p) return;
  std::size_t expansions = 0, overruns = 0;
  planner::PlanResult last;
  for (auto _ : state) {
    last = p->plan(q.start);
    expansions += last.expansions;
    overruns += last.time_s > p->options().deadline_s + 1e-3;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(expansions));
  state.counters["steps"] = static_cast<double>(last.steps.size());
  state.counters["cost"] = last.cost;
  state.counters["bound"] = std::isfinite(last.bound) ? last.bound : -1;
  state.counters["found"] = last.status == planner::PlanStatus::Found;
  state.counters["deadline_overruns"] = static_cast<double>(overruns);
  state.counters["heuristic_ms"] = p->heuristic_upkeep_s() * 1e3;
  state.counters["expansions"] = static_cast<double>(last.expansions);
  // How much of the plan's cost the heuristic sees from the start (1: all of it).
  state.counters["h_start"] = last.cost > 0 ? p->heuristic_at(last.start) / last.cost : 0.0;
}

// After the robot takes two steps of a lab plan: the replan with reuse against a plan from scratch.
// `which` is step, obstacle or goal, at epsilon 3; with a loop- prefix, in the options `stepmap
// demo` plans with (mode "loop", its reuse_epsilon as the closed loop sets it).
void replan_bench(benchmark::State& state, std::string which, bool reuse) {
  const Query q = make_query("lab");
  const bool loop = which.rfind("loop-", 0) == 0;
  if (loop) which = which.substr(5);
  planner::PlannerOptions o = mode_options(loop ? "loop" : "eps3");
  o.reuse_epsilon = loop ? o.epsilon + 0.5 : 3.0;
  auto p = make_planner(state, q, o);
  if (!p) return;
  const planner::PlanResult first = p->plan(q.start);
  if (first.status != planner::PlanStatus::Found || first.steps.size() < 6) {
    state.SkipWithError("no first plan");
    return;
  }
  const planner::Stance after = planner::stance_after(first.start, std::span(first.steps).first(2));
  if (which == "obstacle") {
    const auto& s = first.steps[first.steps.size() / 2].pose;
    OccupancyGrid* m = p->mutable_terrain().mutable_occupancy();
    test::mark(*m, s.x - 0.15, s.y - 0.15, s.x + 0.15, s.y + 0.15, kOccOccupied);
    p->terrain_changed(0, 0, m->grid.width - 1, m->grid.height - 1);
  } else if (which == "goal") {
    (void)p->set_goal(planner::stance_at(3.4, 3.3, M_PI / 3, Foot::Left, 0.19));
  }
  std::size_t expansions = 0;
  planner::PlanResult last;
  for (auto _ : state) {
    last = reuse ? p->replan(after, first) : p->plan(after);
    expansions += last.expansions;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(expansions));
  state.counters["expansions"] = static_cast<double>(last.expansions);
  state.counters["found"] = last.status == planner::PlanStatus::Found;
  state.counters["reused"] = last.reused;
  state.counters["cost"] = last.cost;
}

// An obstacle put onto the lab plan at 15 places (squares of 0.2, 0.3 and 0.5 m, centred on the
// step at 30 % to 70 % of the plan), after the robot's first two steps: every replan of the
// sweep per iteration, with reuse (modes eps3-repair and loop-repair: the detour repair first)
// or from scratch. One placement is a single draw of a search that is sensitive to where the
// obstacle lands; the sweep is the figure to judge the repair by. Counters: repaired (of 15) and
// expansions (total).
void replan_sweep_bench(benchmark::State& state, std::string mode, bool reuse) {
  struct Case {
    std::optional<planner::FootstepPlanner> planner;
    planner::Stance after;
    planner::PlanResult first;
  };
  std::vector<Case> cases;
  for (double half : {0.1, 0.15, 0.25}) {
    for (double frac : {0.3, 0.4, 0.5, 0.6, 0.7}) {
      const Query q = make_query("lab");
      // "<options>" or "<options>-repair", the detour repair on (it is off by default).
      const std::string options = mode.substr(0, mode.find("-repair"));
      planner::PlannerOptions o = mode_options(options);
      o.reuse_epsilon = options == "eps3" ? 3.0 : o.epsilon + 0.5;
      if (options != mode) o.repair_expansions = 2000;
      Case c;
      c.planner = make_planner(state, q, o);
      if (!c.planner) return;
      c.first = c.planner->plan(q.start);
      if (c.first.status != planner::PlanStatus::Found || c.first.steps.size() < 6) {
        state.SkipWithError("no first plan");
        return;
      }
      c.after = planner::stance_after(c.first.start, std::span(c.first.steps).first(2));
      const auto& s = c.first.steps[static_cast<std::size_t>(frac * c.first.steps.size())].pose;
      OccupancyGrid* m = c.planner->mutable_terrain().mutable_occupancy();
      test::mark(*m, s.x - half, s.y - half, s.x + half, s.y + half, kOccOccupied);
      c.planner->terrain_changed(0, 0, m->grid.width - 1, m->grid.height - 1);
      cases.push_back(std::move(c));
    }
  }
  std::size_t expansions = 0, repaired = 0, sweep_expansions = 0;
  for (auto _ : state) {
    repaired = sweep_expansions = 0;
    for (Case& c : cases) {
      const planner::PlanResult r =
          reuse ? c.planner->replan(c.after, c.first) : c.planner->plan(c.after);
      sweep_expansions += r.expansions;
      repaired += r.reused && r.status == planner::PlanStatus::Found;
    }
    expansions += sweep_expansions;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(expansions));
  state.counters["repaired"] = static_cast<double>(repaired);
  state.counters["expansions"] = static_cast<double>(sweep_expansions);
}

// The free-space table's build, done once when a planner is made: `lattice` is "1cm-5deg" (the
// default lattice, the table capped at its default cell budget) or "2cm-15deg" (the loop's),
// over the lab map's diagonal. items_per_second = table cells per second.
void free_space_table_bench(benchmark::State& state, double lattice_xy, std::uint32_t bins) {
  const RobotModel robot = robot_preset("hrp2").value();
  const planner::PlannerOptions o;
  planner::StepCosts costs{o.step_cost, o.turn_cost, o.side_cost, o.goal_tolerance_xy,
                           o.goal_tolerance_theta};
  std::size_t cells = 0;
  for (auto _ : state) {
    const planner::FreeSpaceCost t = planner::FreeSpaceCost::build(
        robot, costs, lattice_xy, bins, std::hypot(4.0, 4.0) + 0.37, o.free_space_max_cells);
    cells = (2 * std::size_t(t.half()) + 1) * (2 * std::size_t(t.half()) + 1) * bins;
    benchmark::DoNotOptimize(t.at(planner::Foot::Left, 0, 0, 0));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(cells * state.iterations()));
  state.counters["cells"] = static_cast<double>(cells);
}

// A plan at epsilon 1.5 with its bound, the heuristic's upkeep included, after the goal moves
// 0.5 m (set_goal between the query's goal and one 0.5 m back along x, then a plan from the
// query's start, in the loop's options): what the goal "a plan at epsilon <= 1.5 including
// heuristic upkeep" measures. Beyond 0.3 m the field's distances are seeded again from the new
// goal and settled as far as the plan from the start needs (1.5 times the start's distance plus
// 1 m); its wall layer, the map's, stays. A move within 0.3 m keeps the field (its bounds are
// lowered by the move). Counters: heuristic_ms (the upkeep: seeding and settling) and plan_ms
// (the rest).
void goal_upkeep_bench(benchmark::State& state, std::string map) {
  const Query q = make_query(map);
  auto p = make_planner(state, q, mode_options("loop"));
  if (!p) return;
  planner::Stance moved = q.goal;
  moved.left.x -= 0.5;
  moved.right.x -= 0.5;
  bool back = false;
  double upkeep = 0, planning = 0;
  planner::PlanResult last;
  for (auto _ : state) {
    if (!p->set_goal(back ? q.goal : moved).ok()) {
      state.SkipWithError("the moved goal is not standable");
      return;
    }
    const double set_goal_s = p->heuristic_upkeep_s();
    last = p->plan(q.start);
    upkeep += p->heuristic_upkeep_s();
    planning += last.time_s - (p->heuristic_upkeep_s() - set_goal_s);
    back = !back;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["heuristic_ms"] = 1e3 * upkeep / n;
  state.counters["plan_ms"] = 1e3 * planning / n;
  state.counters["found"] = last.status == planner::PlanStatus::Found;
  state.counters["bound"] = last.bound;
  state.counters["expansions"] = static_cast<double>(last.expansions);
}

}  // namespace

void register_planner_benchmarks() {
  for (const char* map : {"lab", "real", "stairs"}) {
    benchmark::RegisterBenchmark((std::string("planner/goal_upkeep/") + map).c_str(),
                                 goal_upkeep_bench, map)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark("planner/free_space_table/1cm-5deg", free_space_table_bench, 0.01,
                               72u)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("planner/free_space_table/2cm-15deg", free_space_table_bench, 0.02,
                               24u)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  for (const char* map : {"lab", "real", "cluttered", "stairs"}) {
    for (const char* mode : {"eps3", "eps1.5", "anytime", "table-eps1", "table-eps1.5", "loop",
                             "loop-eps1", "heading-eps3", "heading-loop", "heading-loop-eps1"}) {
      benchmark::RegisterBenchmark((std::string("planner/plan/") + map + "/" + mode).c_str(),
                                   plan_bench, map, mode)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  for (const char* which :
       {"step", "obstacle", "goal", "loop-step", "loop-obstacle", "loop-goal"}) {
    for (bool reuse : {true, false}) {
      benchmark::RegisterBenchmark(
          (std::string("planner/replan/") + which + "/" + (reuse ? "reuse" : "scratch")).c_str(),
          replan_bench, which, reuse)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  for (const char* mode : {"eps3", "eps3-repair", "loop", "loop-repair"}) {
    for (bool reuse : {true, false}) {
      benchmark::RegisterBenchmark((std::string("planner/replan/obstacle-sweep-") + mode + "/" +
                                    (reuse ? "reuse" : "scratch"))
                                       .c_str(),
                                   replan_sweep_bench, mode, reuse)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
}

}  // namespace stepmap::bench
