#include "loop/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

namespace stepmap::loop {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The planner on this frame's view: made on the first frame, then given the view.
Status give_planner_the_view(const LoopSettings& settings, const RobotModel& robot,
                             const OccupancyGrid& occupancy, const HeightMap& heights,
                             bool with_heights, std::optional<planner::FootstepPlanner>& planner) {
  if (planner) return planner->update_maps(&occupancy, with_heights ? &heights : nullptr);
  auto terrain = planner::Terrain::create(
      occupancy, with_heights ? std::optional<HeightMap>(heights) : std::nullopt,
      settings.view.flat_obstacles);
  if (!terrain) return terrain.error();
  auto created = planner::FootstepPlanner::create(robot, std::move(*terrain), settings.planner);
  if (!created) return created.error();
  planner.emplace(std::move(*created));
  return ok_status();
}

}  // namespace

planner::PlannerOptions replanning_options(const RobotModel& robot, double epsilon,
                                           std::size_t expansions) {
  planner::PlannerOptions options;
  options.epsilon = epsilon;
  options.deadline_s = robot.step_cycle_s;
  // The turns and side steps near a goal cost the distance heuristic whole plateaus of
  // expansions; the free-space table knows them, and is a proven lower bound.
  options.free_space_heuristic = true;
  // A lattice as fine as the robot needs and no finer: the heading bin is the largest that holds
  // every turn of the library exactly (15 degrees for HRP-2's 15 and 30 degree turns, 20 for
  // NAO's), and a long-stepping robot gets 2 cm cells (the maps' own; its steps are 10-30 cm).
  // Each halving of a lattice axis is a halving of the states a search must fill before a
  // detour around a new obstacle shows.
  long gcd_tenths = 0;
  for (const StepDelta& s : robot.steps) {
    gcd_tenths = std::gcd(gcd_tenths, std::lround(std::abs(s.dtheta) * 1800 / std::numbers::pi));
  }
  if (gcd_tenths > 0 && 3600 % gcd_tenths == 0 && 3600 / gcd_tenths >= 12)
    options.heading_bins = static_cast<std::uint32_t>(3600 / gcd_tenths);
  options.lattice_xy = max_step_reach(robot) > 0.2 ? 0.02 : 0.01;
  // The distance field on cells of two lattice spacings: after a goal move its settling falls
  // with the square of the cell, while the free-space table carries the heuristic in the open.
  // A wall thinner than two such cells no longer proves a goal behind it unreachable
  // (distance_field.h): the search then proves it by running out of stances
  // (docs/PERFORMANCE.md, "the distance field's cell").
  options.field_cell = 2 * options.lattice_xy;
  options.reuse_epsilon = std::max(options.reuse_epsilon, epsilon + 0.5);
  // No detour repair: the loop meets its deadline without it, and its plans hug the old plan,
  // which leads the robot along boxes into pockets that a noisy height map then closes
  // (docs/PERFORMANCE.md, "the detour repair").
  options.repair_expansions = 0;
  if (expansions > 0) {
    options.max_expansions = expansions;
    options.deadline_s = std::numeric_limits<double>::infinity();
  }
  return options;
}

Status run_closed_loop(const LoopSettings& settings, const RobotModel& robot,
                       Perception& perception, GoalPolicy& goal_policy, Stepper& stepper,
                       LoopObserver& observer, RunLog& log) {
  if (settings.view.margins.empty()) return make_error("the planner's view has no margin");
  LoopTotals& totals = log.totals;
  std::optional<planner::FootstepPlanner> footstep_planner;
  std::optional<planner::PlanResult> previous;
  OccupancyGrid view_occupancy;
  HeightMap view_heights;
  double now = 0;
  // A cycle the robot stands through: it looks again one step cycle later.
  auto stand = [&](nlohmann::json& entry) {
    log.entries.push_back(std::move(entry));
    now += settings.step_cycle_s;
  };
  for (std::uint32_t k = 0; k <= settings.max_steps; ++k) {
    const auto cycle0 = Clock::now();
    nlohmann::json entry{{"k", k}, {"t", now}};
    const Tick tick{k, now, previous ? &*previous : nullptr, &entry};
    observer.before_frame(tick);
    auto percept = perception.perceive(tick);
    if (!percept) {
      totals.now = now;
      return percept.error();
    }
    if (!percept->refused.empty()) {
      entry["refused"] = percept->refused;
      ++totals.refused;
      stand(entry);
      continue;
    }
    ++totals.frames;
    const auto decide0 = Clock::now();
    const Soles soles{{percept->stance.left, percept->stance.right}, percept->sole_z};
    const bool with_heights = percept->heights != nullptr;
    auto view_at = [&](double margin) {
      make_planner_view(settings.view, robot, settings.planner, *percept->occupancy,
                        percept->heights, soles, margin, view_occupancy, view_heights);
    };
    view_at(settings.view.margins.front());
    if (Status given = give_planner_the_view(settings, robot, view_occupancy, view_heights,
                                             with_heights, footstep_planner);
        !given) {
      totals.now = now;
      return given;
    }
    const GoalPolicy::Decision goal =
        goal_policy.update(tick, *percept, view_occupancy, *footstep_planner);
    if (goal.drop_plan) previous.reset();
    if (!goal.have_goal) {
      totals.decide_s += seconds_since(decide0);
      stand(entry);
      continue;
    }
    const planner::Stance& stance = percept->stance;
    bool at_goal = footstep_planner->at_goal(stance);
    std::optional<planner::PlanResult> plan;
    if (!at_goal && k < settings.max_steps) {
      plan =
          previous ? footstep_planner->replan(stance, *previous) : footstep_planner->plan(stance);
      // Boxed in by the margins: step out on smaller ones. The first margin is back next cycle.
      for (std::size_t m = 1; m < settings.view.margins.size(); ++m) {
        if (!plan->steps.empty() || plan->status == planner::PlanStatus::Found) break;
        view_at(settings.view.margins[m]);
        if (!footstep_planner->update_maps(&view_occupancy, with_heights ? &view_heights : nullptr))
          break;
        plan = footstep_planner->plan(stance);
        entry["margin_m"] = settings.view.margins[m];
        ++totals.relaxed;
      }
      ++totals.replans;
      totals.reused += plan->reused_steps > 0 ? 1 : 0;
      totals.overruns += plan->time_s > settings.planner.deadline_s + 0.001 ? 1 : 0;
      totals.plan_time_s += plan->time_s;
      totals.max_plan_time_s = std::max(totals.max_plan_time_s, plan->time_s);
      entry["plan"] = RunLog::plan_json(*plan);
      // The planner's own goal test, on the lattice, says the robot stands at the goal.
      at_goal = plan->status == planner::PlanStatus::Found && plan->steps.empty();
    }
    totals.decide_s += seconds_since(decide0);
    observer.decided(tick, *percept, *footstep_planner,
                     plan ? plan->steps : std::vector<planner::Footstep>{}, at_goal);
    if (at_goal) {
      totals.reached = true;
      entry["at_goal"] = true;
      log.entries.push_back(std::move(entry));
      break;
    }
    if (!plan) {
      totals.stop_reason =
          "the step limit (" + std::to_string(settings.max_steps) + ") was reached";
      log.entries.push_back(std::move(entry));
      break;
    }
    if (plan->steps.empty()) {
      observer.no_plan(tick, *percept, plan->reason, view_occupancy, view_heights,
                       totals.no_plan == 0);
      ++totals.no_plan;
      previous.reset();
      stand(entry);
      if (totals.no_plan > settings.max_no_plan) {
        totals.stop_reason =
            "no plan for " + std::to_string(settings.max_no_plan) + " cycles: " + plan->reason;
        break;
      }
      continue;
    }
    const planner::Footstep next = plan->steps[0];
    auto landing = stepper.take(tick, next);
    if (!landing) {
      totals.now = now;
      return landing.error();
    }
    now = landing->landed_at;
    log.add_step(k, *landing, next);
    entry["step"] = {{"foot", landing->left ? "left" : "right"},
                     {"x", landing->x},
                     {"y", landing->y},
                     {"theta", landing->yaw}};
    if (!std::isnan(landing->clearance_m)) entry["step"]["clearance_m"] = landing->clearance_m;
    log.entries.push_back(std::move(entry));
    previous = std::move(*plan);
    totals.stepped_s += seconds_since(cycle0);
    observer.stepped(Tick{k, now, &*previous, nullptr}, *percept, *landing, *previous);
  }
  totals.now = now;
  return ok_status();
}

}  // namespace stepmap::loop
