#pragma once
// The search over the footstep lattice, for the planner's implementation files: the expansion of
// a stance into its valid successors, the search's two goals (the goal stance, and the tail of
// the previous plan for a repair), the lattice as WeightedAStar's graph, and the search itself.
// Member templates of PlannerCore; not part of its interface.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "stepmap/planner/lattice_keys.h"
#include "stepmap/planner/planner_core.h"

namespace stepmap::planner {

template <class Skip, class Visit, class Prefetch>
void PlannerCore::expand(const Stance& from, const std::uint64_t* support_key, Skip&& skip,
                         Visit&& visit, Prefetch&& prefetch) const {
  const Foot swing = other(from.support);
  const SupportFrame frame = support_frame(from);
  auto land_on = [&](const FootPose& landed, double z) {
    Stance next = from;
    next.support = swing;
    next.foot(swing) = landed;
    next.z(swing) = z;
    return next;
  };
  if (!support_key) {
    for (const StepDelta& step : robot_.steps) {
      const FootPose landed = landing(from, frame, step);
      const std::uint64_t key = lattice_key(landed);
      if (skip(key)) continue;
      Stance next;
      double cost = 0;
      if (transition(from, frame, landed, next, cost)) visit(next, cost, key);
    }
    return;
  }
  // On the lattice: each step's landing key in integers, its envelope, overlap and cost looked up.
  const std::uint64_t k = *support_key;
  const std::uint64_t i = k & 0xFFFFFFull, j = (k >> 24) & 0xFFFFFFull;
  const std::size_t b = (k >> 48) & 0x7FFF;
  const std::size_t n = robot_.steps.size();
  const LatticeStep* steps =
      &lattice_steps_[(std::size_t(from.support) * options_.heading_bins + b) * n];
  auto landing_key = [&](const LatticeStep& st) {
    return ((i + std::uint64_t(std::int64_t(st.di))) & 0xFFFFFFull) |
           (((j + std::uint64_t(std::int64_t(st.dj))) & 0xFFFFFFull) << 24) |
           (std::uint64_t(st.bin) << 48);
  };
  for (std::size_t s = 0; s < n; ++s) {
    if (!steps[s].ok) continue;
    const std::uint64_t key = landing_key(steps[s]);
    prefetch(key);
    footholds_.prefetch(key);
  }
  for (std::size_t s = 0; s < n; ++s) {
    const LatticeStep& st = steps[s];
    if (!st.ok) continue;
    const std::uint64_t key = landing_key(st);
    if (skip(key)) continue;
    const FootPose landed = lattice_pose(key);
    const std::array<Vec2, 4> land = foot_corners(landed, robot_.foot_length, robot_.foot_width,
                                                  bin_cos_[st.bin], bin_sin_[st.bin]);
    const Foothold fh = foothold(landed, key);
    if (!landing_clear(from, frame, landed, land, fh)) continue;
    visit(land_on(landed, fh.z), st.cost, key);
  }
}

struct PlannerCore::StanceGoal {
  const PlannerCore& p;
  // Whether the search may end once its plan is proven within epsilon (stop_once_proven): not in
  // an anytime round after the first, whose point is a better plan rather than a quick one.
  bool may_stop_early = true;
  // h, and the term w added to g to order OPEN: here epsilon h.
  // `key`: the last-placed foot's lattice key when the state lies on the lattice, else null.
  void estimate(const Stance& s, const std::uint64_t* key, double epsilon, double& h,
                double& w) const {
    h = key ? p.h_lattice(s, *key) : p.h(s);
    w = epsilon * h;
  }
  bool close(const Stance& s, std::vector<Footstep>* steps, double& cost) const {
    Footstep closing[2];
    int count = 0;
    if (!p.can_close(s, closing, count, cost)) return false;
    if (steps) steps->assign(closing, closing + count);
    return true;
  }
  double bound(double epsilon) const { return epsilon; }
};

// The goal of a repair: a stance from which the robot can step onto the previous plan's valid
// tail, that is take the tail's next footstep exactly as planned (a target), and the one after
// it, each checked and costed from where the detour really ends (each inside the library's
// envelope, as a closing step is); from there on the stances are the old ones and the rest of
// the tail closes the plan. The detour ends wherever its last foot lets the other reach the
// target footstep, an envelope's worth of poses: asking instead for the last foot within the goal
// tolerance of the tail's own pose of that foot leaves the search on a plateau of near misses.
// The heuristic is the fewest steps that put the other foot onto the nearest target footstep
// (over the larger of the straight and the field's distance, so that it leads around the blockage
// rather than flooding the floor in front of it) plus the tail's cost after it. It bounds detours
// of library steps; the step onto the target may reach into the envelope's corners, past the
// library's reach or turn, where it can count a step too many. No bound rests on it: a repaired
// plan costs at least as much as the best plan to the goal stance, and replan() measures its
// bound against h(current).
struct PlannerCore::RejoinGoal {
  struct Target {
    Foot foot;            // of the foot placed last before the target footstep
    FootPose pose;        // the target footstep: the tail's step `next`, of the other foot
    std::size_t next;     // the tail's step that leaves this stance
    std::size_t checked;  // the tail's steps from `next` on that are re-checked (1 or 2)
    double rest_cost;     // of the tail after those
    double field_value;   // the distance field's value at the target (DistanceField::value_at)
  };
  const PlannerCore& p;
  static constexpr bool may_stop_early = true;  // at its first plan (it proves no bound)
  std::vector<Footstep> tail;                   // the previous plan from the first target's step on
  std::vector<Target> targets;
  // The farthest a landing inside the library's envelope (step_valid) lies from the support foot:
  // a target footstep farther than this from the last-placed foot cannot be stepped onto.
  double envelope_radius = 0;
  // Only the estimated part (the steps onto a target) is weighted by epsilon, not the tail's
  // known cost: weighting that too would draw a weighted search to the targets nearest the goal,
  // however long the way round to them. w <= epsilon h still holds (take the target that gives
  // h), which is all the weighted bound needs.
  void estimate(const Stance& s, const std::uint64_t*, double epsilon, double& h, double& w) const {
    const FootPose& f = s.foot(s.support);
    // The state's field value once, each target's kept: the field's lookups dominate a repair.
    const double here = p.field_.value_at(f.x, f.y);
    h = w = lattice::kInf;
    for (const Target& t : targets) {
      const double dx = f.x - t.pose.x, dy = f.y - t.pose.y;
      const double apart = std::max(std::sqrt(dx * dx + dy * dy),
                                    p.field_.separation_from_values(here, t.field_value));
      const double turn = std::abs(wrap_angle(f.theta - t.pose.theta));
      // The step onto the target is the first of the checked ones: it is in the lower bound.
      const double steps = p.steps_to_pose_lower_bound(apart, turn, s.support != t.foot) +
                           static_cast<double>(t.checked - 1) * p.options_.step_cost;
      h = std::min(h, steps + t.rest_cost);
      w = std::min(w, epsilon * steps + t.rest_cost);
    }
  }
  bool close(const Stance& s, std::vector<Footstep>* steps, double& cost) const {
    const FootPose& f = s.foot(s.support);
    const Target* chosen = nullptr;
    const double reach2 = envelope_radius * envelope_radius;
    for (const Target& t : targets) {
      const double dx = f.x - t.pose.x, dy = f.y - t.pose.y;
      if (t.foot != s.support || dx * dx + dy * dy > reach2) continue;
      Stance at = s;
      double c = t.rest_cost;
      bool ok = true;
      for (std::size_t i = t.next; ok && i < t.next + t.checked; ++i) {
        double step_cost = 0;
        ok = p.step_valid(at, tail[i], &step_cost);
        c += step_cost;
        take_step(at, tail[i]);
      }
      if (ok && (!chosen || c < cost)) {
        chosen = &t;
        cost = c;
      }
    }
    if (!chosen) return false;
    if (steps) steps->assign(tail.begin() + static_cast<std::ptrdiff_t>(chosen->next), tail.end());
    return true;
  }
  double bound(double) const { return lattice::kInf; }
};

// The footstep lattice as WeightedAStar's graph: a state's key from its last-placed foot's
// lattice key (the hint) and support bit, its successors from expand().
struct PlannerCore::LatticeGraph {
  const PlannerCore& p;
  StanceKey key(const Stance& s, const std::uint64_t* hint) const {
    const std::uint64_t last = hint ? *hint : p.lattice_key(s.foot(s.support));
    return {last | (std::uint64_t(s.support) << 63),
            p.options_.stance_states ? p.lattice_key(s.foot(other(s.support))) : 0};
  }
  // A start or seed lies on the lattice unless the goal's new frame moved the lattice off it.
  const std::uint64_t* hint(const Stance& s, std::uint64_t& storage) const {
    const FootPose& f = s.foot(s.support);
    storage = p.lattice_key(f);
    return p.on_lattice(f) ? &storage : nullptr;
  }
  double min_step_cost() const { return p.options_.step_cost; }
  template <class Node, class Skip, class Visit, class Prefetch>
  void expand(const Node& n, Skip&& skip, Visit&& visit, Prefetch&& prefetch) const {
    // With whole stances as states, a landing's state needs the other foot too: nothing is
    // skipped or prefetched by the landing alone.
    const bool by_landing = !p.options_.stance_states;
    const std::uint64_t swing_bit = std::uint64_t(other(n.state.support)) << 63;
    const std::uint64_t here_key = n.key.a & ~(1ull << 63);
    p.expand(
        n.state, n.hinted ? &here_key : nullptr,
        [&](std::uint64_t landing) {
          return by_landing && skip(StanceKey{landing | swing_bit, 0});
        },
        [&](const Stance& next, double cost, std::uint64_t landing) {
          visit(next, cost, &landing);
        },
        [&](std::uint64_t landing) {
          if (by_landing) prefetch(StanceKey{landing | swing_bit, 0});
        });
  }
};

template <class Goal>
PlanResult PlannerCore::search(const Goal& goal, const Stance& start,
                               const std::vector<std::pair<Stance, double>>& seeds,
                               double incumbent_cost, double epsilon, double t0,
                               std::size_t expansion_cap) {
  // The search stops a little before the deadline, to build the result (well under a
  // millisecond: its tables are kept, not freed) and to leave the deadline's 1 ms of slack.
  const GrowthBudget budget(clock_, t0,
                            options_.deadline_s - std::min(0.0015, 0.05 * options_.deadline_s));
  footholds_.set_growth_budget(&budget);
  struct GrowthWindowEnd {
    FootholdCache& cache;
    ~GrowthWindowEnd() { cache.set_growth_budget(nullptr); }
  } growth_window_end{footholds_};
  SearchLimits limits;
  limits.epsilon = epsilon;
  limits.incumbent_cost = incumbent_cost;
  limits.max_expansions = options_.max_expansions;
  limits.spent = &expansions_this_call_;
  limits.expansion_cap = expansion_cap;
  limits.max_states = options_.max_states;
  limits.stop_once_proven = options_.stop_once_proven;
  LatticeGraph graph{*this};
  const SearchOutcome r = search_.run(graph, goal, start, seeds, limits, budget);

  PlanResult out;
  out.start = start;
  out.expansions = r.expansions;
  out.states = r.states;
  out.deadline_hit = r.deadline_hit;
  out.reason = r.reason;
  auto extract = [&](std::uint32_t id) {
    const std::vector<std::uint32_t> path = search_.path_to(id);
    out.steps.clear();
    for (std::size_t k = 1; k < path.size(); ++k) {
      const Stance& s = search_.node(path[k]).state;
      out.steps.push_back({s.support, s.foot(s.support), s.z(s.support)});
    }
    out.cost = search_.node(id).g;
  };
  if (r.end == SearchEnd::Found) {
    extract(r.node);
    std::vector<Footstep> closing;
    double closing_cost = 0;
    goal.close(search_.node(r.node).state, &closing, closing_cost);
    out.steps.insert(out.steps.end(), closing.begin(), closing.end());
    out.cost += closing_cost;
    out.status = PlanStatus::Found;
    out.bound = goal.bound(epsilon);
    if (std::isfinite(out.bound) && out.bound > 1.0) {
      // The popped plan itself is the cheapest entry OPEN had, so the lower bound is at most
      // its cost and the bound at least 1.
      const double lower = search_.lower_bound(search_.node(r.node).g + closing_cost);
      if (lower > 0) out.bound = std::min(out.bound, std::max(1.0, out.cost / lower));
    }
  } else if (r.end == SearchEnd::Partial) {
    extract(r.node);
    out.status = PlanStatus::Partial;
    if (out.reason.empty())
      out.reason = "deadline reached before a complete plan; returning the best partial plan";
  } else if (r.deadline_hit) {  // out of time before the start was stored
    out.status = PlanStatus::NoPlan;
    out.reason = "deadline reached before the search could store its start";
  } else {
    out.status = PlanStatus::NoPlan;
    out.reason = std::isfinite(incumbent_cost) ? "no plan cheaper than the incumbent"
                                               : "goal unreachable: every reachable stance (" +
                                                     std::to_string(r.states) + ") was searched";
  }
  return out;
}

}  // namespace stepmap::planner
