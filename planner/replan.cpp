// Planning and replanning: a plan from a stance, and from a stance along the previous plan,
// keeping, improving or rejoining it.
#include <algorithm>
#include <cmath>

#include "stepmap/planner/lattice_keys.h"
#include "stepmap/planner/lattice_search.h"
#include "stepmap/planner/planner_core.h"

namespace stepmap::planner {

using namespace lattice;

PlanResult PlannerCore::plan(const Stance& start_in) {
  const double t0 = clock_();
  expansions_this_call_ = 0;
  PlanResult out;
  const Stance start0 = snap(start_in);
  out.start = start0;
  if (!has_goal_) {
    out.reason = "no goal set";
    return out;
  }
  Stance start = start0;
  if (const std::string why = stand(start); !why.empty()) {
    out.reason = "start: " + why;
    return out;
  }
  settle_heuristic(start);
  if (!std::isfinite(h(start))) {
    out.reason = "goal unreachable: no walkable connection between start and goal in the map";
    out.time_s = clock_() - t0;
    return out;
  }
  double eps = options_.epsilon;
  PlanResult best;
  best.start = start;
  best.reason = "no plan";
  double incumbent = kInf;
  std::size_t expansions = 0;
  for (;;) {
    PlanResult r =
        search(StanceGoal{*this, !std::isfinite(incumbent)}, start, {}, incumbent, eps, t0);
    expansions += r.expansions;
    if (r.status == PlanStatus::Found) {
      incumbent = r.cost;
      best = r;
    } else if (best.status != PlanStatus::Found) {
      best = r;
    } else if (r.status == PlanStatus::NoPlan && !r.deadline_hit) {
      // This round found nothing cheaper than the incumbent: it is within this round's epsilon
      // (within 1, i.e. optimal, after the epsilon = 1 round).
      best.bound = std::min(best.bound, eps);
    }
    if (r.deadline_hit) best.deadline_hit = true;
    if (!options_.anytime || eps <= 1.0 || r.deadline_hit || r.status == PlanStatus::Partial ||
        best.bound <= 1.0)
      break;
    // The next round runs at no more than the bound already proven, which may be well inside
    // this round's epsilon (a round above it could prove nothing new). Stepping on down from there
    // rather than jumping to 1 keeps a round that can end inside the deadline: a jump to 1 can
    // spend the rest of the deadline without a plan.
    eps = std::max(1.0, std::min(eps - options_.epsilon_step, best.bound));
  }
  best.expansions = expansions;
  best.time_s = clock_() - t0;
  return best;
}

PlanResult PlannerCore::replan(const Stance& current_in, const PlanResult& previous) {
  const double t0 = clock_();
  expansions_this_call_ = 0;
  Stance current = snap(current_in);
  if (const std::string why = stand(current); !why.empty()) {
    PlanResult out;
    out.start = current;
    out.reason = "current stance: " + why;
    return out;
  }
  settle_heuristic(current);
  // Where along the previous plan the robot stands: the stance after step k.
  // The robot lands a little off the plan (a centimetre, a degree or two) and then snaps to the
  // lattice, which a moved goal may have moved (with the free-space table it lies in the goal's
  // frame): the planned pose snapped to the old lattice and the real one to the new may then lie
  // a cell diagonal and a heading bin apart, and it is still the planned node. Matching decides
  // only where reuse starts; every reused step is checked again from the real stance.
  const double q = options_.lattice_xy, bin = 2 * M_PI / options_.heading_bins;
  const double same_xy = std::max(0.02, q * M_SQRT2 + 0.01);
  const double same_theta = std::max(0.09, bin + 0.03);
  auto same = [&](const FootPose& a, const FootPose& b) {
    return std::hypot(a.x - b.x, a.y - b.y) < same_xy &&
           std::abs(wrap_angle(a.theta - b.theta)) < same_theta;
  };
  std::size_t k = previous.steps.size() + 1;
  {
    Stance s = previous.start;
    if (s.support == current.support && same(s.left, current.left) && same(s.right, current.right))
      k = 0;
    for (std::size_t i = 0; i < previous.steps.size() && k > previous.steps.size(); ++i) {
      take_step(s, previous.steps[i]);
      if (s.support == current.support && same(s.left, current.left) &&
          same(s.right, current.right))
        k = i + 1;
    }
  }
  if (k > previous.steps.size()) return plan(current_in);

  // The still-valid prefix of what remains, walked from the current stance.
  std::vector<std::pair<Stance, double>> prefix;
  Stance s = current;
  double g = 0;
  for (std::size_t i = k; i < previous.steps.size(); ++i) {
    double cost = 0;
    if (!step_valid(s, previous.steps[i], &cost)) break;
    s.support = previous.steps[i].foot;
    s.foot(s.support) = previous.steps[i].pose;
    s.z(s.support) = foothold(previous.steps[i].pose).z;
    g += cost;
    prefix.push_back({s, g});
  }
  const bool complete = prefix.size() == previous.steps.size() - k &&
                        (prefix.empty() ? at_goal(current) : at_goal(s));

  if (complete) {
    // The rest of the previous plan is still valid and still reaches the goal.
    PlanResult out;
    out.status = PlanStatus::Found;
    out.start = current;
    for (std::size_t i = k; i < previous.steps.size(); ++i) out.steps.push_back(previous.steps[i]);
    for (std::size_t i = 0; i < out.steps.size(); ++i)
      out.steps[i].z = prefix[i].first.z(out.steps[i].foot);
    out.cost = g;
    out.reused = true;
    out.reused_steps = prefix.size();
    return keep_or_improve(std::move(out), current, prefix, t0);
  }
  // Part of the plan is blocked: first try to step around the blockage back onto the plan's
  // still-valid tail (a short search), and keep that when it is provably within reuse_epsilon
  // of optimal, or when a full search finds nothing better.
  const std::size_t blocked = k + prefix.size();
  std::size_t repair_spent = 0;  // expansions of a repair that found no way back
  if (blocked < previous.steps.size() && options_.repair_expansions > 0) {
    PlanResult around = rejoin(current, previous, blocked, prefix, t0);
    if (around.status == PlanStatus::Found)
      return keep_or_improve(std::move(around), current, prefix, t0);
    repair_spent = around.expansions;
  }
  // The goal moved, or there is no short way back onto the plan: search from the current stance,
  // seeded with the valid prefix so the search can continue from its end.
  PlanResult r = search(StanceGoal{*this}, current, prefix, kInf, options_.epsilon, t0);
  if (r.status == PlanStatus::NoPlan && !std::isfinite(h(current))) {
    r.reason = "goal unreachable: no walkable connection between start and goal in the map";
  }
  r.reused_steps = prefix.size();
  r.expansions += repair_spent;
  r.time_s = clock_() - t0;
  return r;
}

PlanResult PlannerCore::keep_or_improve(PlanResult kept, const Stance& current,
                                        const std::vector<std::pair<Stance, double>>& prefix,
                                        double t0) {
  const double lower = h(current);  // bounds the optimal cost from below
  kept.bound = lower > 0 ? kept.cost / lower : (kept.cost == 0 ? 1.0 : kInf);
  if (kept.bound > options_.reuse_epsilon) {
    PlanResult better = search(StanceGoal{*this}, current, prefix, kept.cost, options_.epsilon, t0);
    better.expansions += kept.expansions;
    if (better.status == PlanStatus::Found) {
      better.reused_steps = prefix.size();
      better.time_s = clock_() - t0;
      return better;
    }
    // Nothing cheaper: the kept plan is within this search's epsilon, if it ran to the end.
    if (!better.deadline_hit) kept.bound = std::min(kept.bound, options_.epsilon);
    kept.expansions = better.expansions;
    kept.deadline_hit = better.deadline_hit;
  }
  kept.time_s = clock_() - t0;
  return kept;
}

PlanResult PlannerCore::rejoin(const Stance& current, const PlanResult& previous,
                               std::size_t blocked,
                               const std::vector<std::pair<Stance, double>>& prefix, double t0) {
  PlanResult none;
  none.start = current;
  const std::vector<Footstep>& steps = previous.steps;
  const std::size_t n = steps.size();
  if (blocked >= n) return none;
  // The tail is worth rejoining only if it still ends at the goal.
  if (!at_goal(stance_after(previous.start, steps))) return none;
  // The previous plan's stances from the blocked step on, on the current map: whether each step
  // after the blocked one is still valid from the stance before it, and its cost.
  std::vector<char> valid(n, 0), lands(n, 0), stands(n, 0);
  std::vector<double> cost(n, 0);
  std::vector<Footstep> refreshed(steps.begin(), steps.end());
  Stance s = prefix.empty() ? current : prefix.back().first;
  for (std::size_t i = blocked; i < n; ++i) {
    const Foothold fh = foothold(steps[i].pose);
    refreshed[i].z = fh.ok ? fh.z : 0.0;
    if (i > blocked) valid[i] = step_valid(s, refreshed[i], &cost[i]);
    // Both feet of the stance after step i stand: this one, and the one placed before it (before
    // the blocked step, a foot of the valid prefix).
    lands[i] = fh.ok;
    stands[i] = fh.ok && (i == blocked || lands[i - 1]);
    take_step(s, refreshed[i]);
  }
  // Targets: the first few stances from which the whole rest of the plan is valid, nearest the
  // blockage first (the detour is shortest there).
  constexpr std::size_t kTargets = 6;
  std::vector<char> tail_valid(n, 0);
  tail_valid[n - 1] = 1;
  for (std::size_t i = n - 1; i-- > blocked;) tail_valid[i] = tail_valid[i + 1] && valid[i + 1];
  std::size_t first = n;
  for (std::size_t m = blocked; m + 1 < n; ++m) {
    if (tail_valid[m] && stands[m]) {
      first = m;
      break;
    }
  }
  // A short tail is not worth it: stepping back onto a stance a few steps from the goal is a
  // search as hard as reaching the goal itself (docs/PERFORMANCE.md, "the detour repair", has
  // the tails tried).
  constexpr std::size_t kMinTail = 5;
  if (first == n || n - first < kMinTail) return none;
  RejoinGoal goal{
      *this, {refreshed.begin() + static_cast<std::ptrdiff_t>(first), refreshed.end()}, {}};
  std::vector<double> rest_from(n + 1, 0);  // the cost of steps i .. n - 1
  for (std::size_t i = n; i-- > first;) rest_from[i] = rest_from[i + 1] + cost[i];
  for (std::size_t m = first; m + 1 < n && goal.targets.size() < kTargets; ++m) {
    if (!tail_valid[m] || !stands[m]) continue;
    const std::size_t checked = std::min<std::size_t>(2, n - (m + 1));
    const FootPose& onto = steps[m + 1].pose;
    goal.targets.push_back({steps[m].foot, onto, m + 1 - first, checked, rest_from[m + 1 + checked],
                            field_.value_at(onto.x, onto.y)});
  }
  {
    const double q = options_.lattice_xy;
    goal.envelope_radius =
        std::hypot(std::max(std::abs(envelope_.lo.dx), std::abs(envelope_.hi.dx)) + q,
                   std::max(std::abs(envelope_.lo.dy), std::abs(envelope_.hi.dy)) + q) +
        1e-9;
  }
  // A detour is a few steps: options_.repair_expansions at most, or it is no repair (what a
  // failed repair spent is added to the full search's count). It is greedy, epsilon 3 at least:
  // its plan is kept only when replan() proves it within reuse_epsilon of optimal, so its own
  // bound does not matter, and at the planner's epsilon it took many times the expansions.
  constexpr double kRepairEpsilon = 3.0;
  PlanResult r = search(goal, current, prefix, kInf, std::max(kRepairEpsilon, options_.epsilon), t0,
                        options_.repair_expansions);
  if (r.status != PlanStatus::Found) {
    none.expansions = r.expansions;
    return none;
  }
  // What of the previous plan the repaired one kept: the prefix it went on from and the tail it
  // rejoined.
  r.reused = true;
  auto same = [&](const Footstep& a, const Footstep& b) {
    return a.foot == b.foot && lattice_key(a.pose) == lattice_key(b.pose);
  };
  const std::size_t k = blocked - prefix.size();
  std::size_t front = 0, back = 0;
  while (front < r.steps.size() && front < prefix.size() && same(r.steps[front], steps[k + front]))
    ++front;
  while (back + front < r.steps.size() && back < n - first &&
         same(r.steps[r.steps.size() - 1 - back], steps[n - 1 - back]))
    ++back;
  r.reused_steps = front + back;
  return r;
}

}  // namespace stepmap::planner
