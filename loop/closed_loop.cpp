#include "stepmap/loop/closed_loop.h"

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

// The planner on the view at one margin: made on the first frame, then given the cells that
// changed.
Status give_planner_the_view(const LoopSettings& settings, const RobotModel& robot,
                             const PlannerView::Taken& view,
                             std::optional<planner::FootstepPlanner>& planner) {
  if (planner) return planner->update_maps(view.occupancy, view.heights, view.changed);
  auto terrain = planner::Terrain::create(
      *view.occupancy, view.heights ? std::optional<HeightMap>(*view.heights) : std::nullopt,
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

namespace {

// One run of the loop: the planner, the plan being followed, the view and the clock, from one
// stance change to the next.
class LoopRun {
 public:
  LoopRun(const LoopSettings& settings, const RobotModel& robot, Perception& perception,
          GoalPolicy& goal, Stepper& stepper, LoopObserver& observer, RunLog& log)
      : settings_(settings),
        robot_(robot),
        perception_(perception),
        goal_(goal),
        stepper_(stepper),
        observer_(observer),
        log_(log),
        totals_(log.totals),
        view_(settings.view, robot, settings.planner) {}

  // Stance change k; `done` when the run ends with it.
  Status cycle(std::uint32_t k, bool& done);
  double now() const { return now_; }

 private:
  Tick tick(std::uint32_t k, nlohmann::json* entry) const {
    return {k, now_, previous_ ? &*previous_ : nullptr, entry};
  }
  // A cycle the robot stands through: it looks again one step cycle later.
  void stand(nlohmann::json& entry) {
    log_.entries.push_back(std::move(entry));
    now_ += settings_.step_cycle_s;
  }
  // The map's floor under the robot's own soles against the legs' heights, per frame.
  void log_sole_step(nlohmann::json& entry) {
    const std::array<double, 2> step = view_.sole_step();
    if (std::isnan(step[0]) && std::isnan(step[1])) return;
    auto mm = [](double s) {
      return std::isnan(s) ? nlohmann::json(nullptr) : nlohmann::json(1000 * s);
    };
    entry["sole_step_mm"] = {mm(step[0]), mm(step[1])};
    for (double s : step) {
      if (!std::isnan(s) && !(std::abs(s) <= totals_.max_sole_step))
        totals_.max_sole_step = std::abs(s);
    }
  }
  // The time from the percept to the decision, in the totals and as this cycle's "plan" stage.
  void decided_after(Clock::time_point decide0, nlohmann::json& entry) {
    const double decide_s = seconds_since(decide0);
    totals_.decide_s += decide_s;
    nlohmann::json& stages = entry["stage_ms"];  // the perception's stages, if it timed them
    if (!stages.is_object()) stages = nlohmann::json::object();
    stages["plan"] = 1000 * decide_s;
  }
  // The view at margin m handed to the planner.
  Status view_at(std::size_t m) {
    view_taken_ = view_.take(m);
    return give_planner_the_view(settings_, robot_, view_taken_, planner_);
  }
  // The plan from the stance: replanned from the plan being followed, or planned; when none is
  // found, planned again on each smaller margin in turn.
  Result<planner::PlanResult> plan_from(const Percept& percept, nlohmann::json& entry);
  Status step(const Tick& tick, const Percept& percept, planner::PlanResult plan,
              nlohmann::json& entry, Clock::time_point cycle0);

  const LoopSettings& settings_;
  const RobotModel& robot_;
  Perception& perception_;
  GoalPolicy& goal_;
  Stepper& stepper_;
  LoopObserver& observer_;
  RunLog& log_;
  LoopTotals& totals_;
  std::optional<planner::FootstepPlanner> planner_;
  std::optional<planner::PlanResult> previous_;
  PlannerView view_;
  PlannerView::Taken view_taken_;
  double now_ = 0;
};

Status LoopRun::cycle(std::uint32_t k, bool& done) {
  const auto cycle0 = Clock::now();
  nlohmann::json entry{{"k", k}, {"t", now_}};
  observer_.before_frame(tick(k, &entry));
  auto percept = perception_.perceive(tick(k, &entry));
  if (!percept) return percept.error();
  if (!percept->refused.empty()) {
    entry["refused"] = percept->refused;
    ++totals_.refused;
    stand(entry);
    return ok_status();
  }
  if (!percept->occupancy) return make_error("perception gave no occupancy grid");
  ++totals_.frames;
  const auto decide0 = Clock::now();
  const Soles soles{{percept->stance.left, percept->stance.right}, percept->sole_z};
  STEPMAP_TRY(view_.update(*percept->occupancy, percept->heights, soles));
  log_sole_step(entry);
  STEPMAP_TRY(view_at(0));
  const GoalPolicy::Decision goal =
      goal_.update(tick(k, &entry), *percept, *view_taken_.occupancy, *planner_);
  if (!goal.refused.empty()) {
    entry["goal_refused"] = goal.refused;
    ++totals_.goal_refused;
  }
  if (goal.drop_plan) previous_.reset();
  if (!goal.have_goal) {
    decided_after(decide0, entry);
    stand(entry);
    return ok_status();
  }
  bool at_goal = planner_->at_goal(percept->stance);
  std::optional<planner::PlanResult> plan;
  if (!at_goal && k < settings_.max_steps) {
    auto planned = plan_from(*percept, entry);
    if (!planned) return planned.error();
    plan = std::move(*planned);
    // The planner's own goal test, on the lattice, says the robot stands at the goal.
    at_goal = plan->status == planner::PlanStatus::Found && plan->steps.empty();
  }
  decided_after(decide0, entry);
  static const std::vector<planner::Footstep> kNoSteps;
  observer_.decided(tick(k, &entry), *percept, *planner_, plan ? plan->steps : kNoSteps, at_goal);
  done = true;
  if (at_goal) {
    totals_.reached = true;
    entry["at_goal"] = true;
    log_.entries.push_back(std::move(entry));
    return ok_status();
  }
  if (!plan) {
    totals_.stop_reason =
        "the step limit (" + std::to_string(settings_.max_steps) + ") was reached";
    log_.entries.push_back(std::move(entry));
    return ok_status();
  }
  if (plan->steps.empty()) {
    static const HeightMap kNoHeights;
    observer_.no_plan(tick(k, &entry), *percept, plan->reason, *view_taken_.occupancy,
                      view_taken_.heights ? *view_taken_.heights : kNoHeights,
                      totals_.no_plan == 0);
    ++totals_.no_plan;
    previous_.reset();
    stand(entry);
    done = totals_.no_plan > settings_.max_no_plan;
    if (done) {
      totals_.stop_reason =
          "no plan for " + std::to_string(settings_.max_no_plan) + " cycles: " + plan->reason;
    }
    return ok_status();
  }
  done = false;
  return step(tick(k, &entry), *percept, std::move(*plan), entry, cycle0);
}

Result<planner::PlanResult> LoopRun::plan_from(const Percept& percept, nlohmann::json& entry) {
  const planner::Stance& stance = percept.stance;
  planner::PlanResult plan =
      previous_ ? planner_->replan(stance, *previous_) : planner_->plan(stance);
  // Boxed in by the margins: step out on smaller ones. The first margin is back next cycle.
  for (std::size_t m = 1; m < settings_.view.margins.size(); ++m) {
    if (!plan.steps.empty() || plan.status == planner::PlanStatus::Found) break;
    if (!view_at(m)) break;
    plan = planner_->plan(stance);
    entry["margin_m"] = settings_.view.margins[m];
    ++totals_.relaxed;
  }
  ++totals_.replans;
  totals_.partial += plan.status == planner::PlanStatus::Partial ? 1 : 0;
  totals_.reused += plan.reused_steps > 0 ? 1 : 0;
  totals_.overruns += plan.time_s > settings_.planner.deadline_s + 0.001 ? 1 : 0;
  totals_.plan_time_s += plan.time_s;
  totals_.max_plan_time_s = std::max(totals_.max_plan_time_s, plan.time_s);
  entry["plan"] = RunLog::plan_json(plan);
  return plan;
}

Status LoopRun::step(const Tick& tick, const Percept& percept, planner::PlanResult plan,
                     nlohmann::json& entry, Clock::time_point cycle0) {
  const planner::Footstep next = plan.steps[0];
  auto landing = stepper_.take(tick, next);
  if (!landing) return landing.error();
  now_ = landing->landed_at;
  log_.add_step(tick.k, *landing, next);
  entry["step"] = {{"foot", landing->left ? "left" : "right"},
                   {"x", landing->x},
                   {"y", landing->y},
                   {"theta", landing->yaw}};
  if (!std::isnan(landing->clearance_m)) entry["step"]["clearance_m"] = landing->clearance_m;
  log_.entries.push_back(std::move(entry));
  previous_ = std::move(plan);
  totals_.stepped_s += seconds_since(cycle0);
  observer_.stepped(Tick{tick.k, now_, &*previous_, nullptr}, percept, *landing, *previous_);
  return ok_status();
}

}  // namespace

Status run_closed_loop(const LoopSettings& settings, const RobotModel& robot,
                       Perception& perception, GoalPolicy& goal, Stepper& stepper,
                       LoopObserver& observer, RunLog& log) {
  if (settings.view.margins.empty()) return make_error("the planner's view has no margin");
  LoopRun run(settings, robot, perception, goal, stepper, observer, log);
  bool done = false;
  Status status = ok_status();
  for (std::uint32_t k = 0; k <= settings.max_steps && !done && status; ++k)
    status = run.cycle(k, done);
  log.totals.now = run.now();
  // The last stance changes were stood through (refused frames, no goal): the limit ended it.
  if (status && !done && !log.totals.reached && log.totals.stop_reason.empty())
    log.totals.stop_reason =
        "the step limit (" + std::to_string(settings.max_steps) + ") was reached";
  return status;
}

}  // namespace stepmap::loop
