#pragma once
// Weighted A* over any graph, with a proven bound (after ARA*, Likhachev et al. 2003), a deadline
// and a budget of expansions, seeds (a chain of states already reached, each the child of the one
// before), an incumbent cost to beat, and tables kept from one search to the next whose growth is
// timed against the deadline (growth_budget.h).
//
// The graph gives the states' keys, their successors and the least cost of a step; the goal gives
// the heuristic (h, and w <= epsilon h that orders OPEN), the goal test with the cost of the steps
// that close a plan, and the bound it proves (infinity: none). A state's `hint` is the graph's own
// handle on it (for the footstep lattice, the last foot's lattice key), opaque to the search.
//
//   Key graph.key(const State&, const std::uint64_t* hint)
//   const std::uint64_t* graph.hint(const State&, std::uint64_t& storage)
//   double graph.min_step_cost()
//   void graph.expand(const Node&, skip(const Key&) -> bool, visit(const State&, double cost,
//                     const std::uint64_t* hint), prefetch(const Key&))
//   void goal.estimate(const State&, const std::uint64_t* hint, double epsilon, double& h,
//                      double& w)
//   bool goal.close(const State&, Steps* steps_or_null, double& cost);  double goal.bound(eps)
//   bool goal.may_stop_early
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "stepmap/planner/growth_budget.h"
#include "stepmap/planner/search_tables.h"

namespace stepmap::planner {

struct SearchLimits {
  double epsilon = 1.0;
  double incumbent_cost = std::numeric_limits<double>::infinity();  // a plan must cost less
  // Expansions: `max_expansions` > 0 over all the searches that share `spent` (one planning call
  // may run several), and `expansion_cap` > 0 for this search alone.
  std::size_t max_expansions = 0;
  std::size_t* spent = nullptr;
  std::size_t expansion_cap = 0;
  std::size_t max_states = std::numeric_limits<std::size_t>::max();  // memory bound
  // End once the cheapest plan queued is proven within epsilon of optimal (a goal that proves no
  // bound: at its first plan), instead of once no state has a smaller g + w.
  bool stop_once_proven = true;
};

enum class SearchEnd {
  Found,    // `node` passed the goal test and its plan was the cheapest thing left
  Partial,  // stopped (deadline, budget, cap, memory) before a plan: `node` is nearest the goal
  // Every state that could beat the incumbent was expanded; or, with deadline_hit, the search
  // had no time to store even its start.
  Exhausted,
};

struct SearchOutcome {
  SearchEnd end = SearchEnd::Exhausted;
  std::uint32_t node = 0;
  bool deadline_hit = false;  // the deadline or the budget of expansions
  std::string reason;         // why it stopped early, when it did
  std::size_t expansions = 0, states = 0;
};

template <class State, class Key, class KeyHash>
class WeightedAStar {
 public:
  static constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
  struct Node {
    State state;
    Key key;
    double g;
    double h;  // admissible
    double w;  // what orders OPEN: f = g + w, with w <= epsilon h
    std::uint32_t parent;
    bool closed;
    bool hinted;  // the graph gave a hint for it
  };

  template <class Graph, class Goal>
  SearchOutcome run(Graph& graph, const Goal& goal, const State& start,
                    const std::vector<std::pair<State, double>>& seeds, const SearchLimits& limits,
                    const GrowthBudget& budget);

  const Node& node(std::uint32_t id) const { return nodes_[id]; }
  std::size_t states() const { return nodes_.size(); }
  // The states from the start to `id`.
  std::vector<std::uint32_t> path_to(std::uint32_t id) const {
    std::vector<std::uint32_t> path;
    for (std::uint32_t c = id; c != kNoParent; c = nodes_[c].parent) path.push_back(c);
    std::reverse(path.begin(), path.end());
    return path;
  }
  // A lower bound on the optimal cost after the last run: the least of `lower`, of g + h over
  // OPEN, and of the improvements weighted A* dropped (ARA*'s INCONS). Every optimal plan has a
  // state that is on OPEN with its optimal g, or closed with a worse g when a step reached it at
  // its optimal g, or was not kept because it could not beat the incumbent.
  double lower_bound(double lower) const {
    lower = std::min(lower, dropped_min_);
    for (const OpenEntry& e : open_) {
      if (e.id & kGoalEntry) {
        lower = std::min(lower, e.g);
        continue;
      }
      const Node& n = nodes_[e.id];
      if (!n.closed && e.g == n.g) lower = std::min(lower, n.g + n.h);
    }
    return lower;
  }

 private:
  // An OPEN entry for a whole plan: a state that passed the goal test, with its closing steps.
  static constexpr std::uint64_t kGoalEntry = 1ull << 40;

  std::vector<Node> nodes_;
  StateIndex<Key, KeyHash> index_;
  OpenList open_;
  double dropped_min_ = std::numeric_limits<double>::infinity();
  // How long each table's last doubling took, for growth_fits().
  double nodes_growth_s_ = 0, index_growth_s_ = 0, open_growth_s_ = 0;
  // A doubling of the nodes or of OPEN that a search put off (it would have run past its stop)
  // is made at the start of the next search, with that search's whole budget ahead: otherwise
  // every later search would fill the same table at the same point and end there early too.
  bool nodes_wanted_ = false, open_wanted_ = false;
};

template <class State, class Key, class KeyHash>
template <class Graph, class Goal>
SearchOutcome WeightedAStar<State, Key, KeyHash>::run(
    Graph& graph, const Goal& goal, const State& start,
    const std::vector<std::pair<State, double>>& seeds, const SearchLimits& limits,
    const GrowthBudget& budget) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double epsilon = limits.epsilon, incumbent_cost = limits.incumbent_cost;
  SearchOutcome out;
  nodes_.clear();
  open_.clear();
  index_.begin();
  bool out_of_time = false;  // a needed growth would have run past the stop
  auto grow_nodes = [&] {
    nodes_.reserve(std::max<std::size_t>(1u << 12, 2 * nodes_.capacity()));
  };
  auto grow_open = [&] {
    open_.grow();
  };
  if (nodes_wanted_ && budget.grow(nodes_growth_s_, grow_nodes)) nodes_wanted_ = false;
  if (open_wanted_ && budget.grow(open_growth_s_, grow_open)) open_wanted_ = false;
  auto push_open = [&](const OpenEntry& e) {
    if (open_.full() && !budget.grow(open_growth_s_, grow_open)) {
      open_wanted_ = out_of_time = true;
      return;
    }
    open_.push(e);
  };
  dropped_min_ = incumbent_cost;
  // Adds or improves a state; its node, or -1 when it is dead (no way to the goal, or it cannot
  // beat the incumbent).
  auto add = [&](const State& s, double g, std::uint32_t parent,
                 const std::uint64_t* hint) -> std::int64_t {
    const Key k = graph.key(s, hint);
    auto* slot = &index_.find(k);
    if (index_.live(*slot)) {
      const std::uint32_t found = slot->id;
      if (g >= slot->g) return found;
      // Weighted A* keeps its bound without re-expansions, the heuristic being consistent, and
      // re-expanding closed states costs far more than it gains. The improvement is dropped,
      // but it still counts toward the proven bound.
      if (slot->closed && epsilon > 1.0) {
        dropped_min_ = std::min(dropped_min_, g + nodes_[found].h);
        return found;
      }
      Node& n = nodes_[found];
      n.g = slot->g = g;
      n.parent = parent;
      n.state = s;  // reached more cheaply, possibly from another state
      n.closed = slot->closed = false;
      push_open({g + n.w, g, found});
      return found;
    }
    double hv = 0, wv = 0;
    goal.estimate(s, hint, epsilon, hv, wv);
    if (!std::isfinite(hv)) return -1;
    if (g + hv >= incumbent_cost) return -1;
    if (nodes_.size() == nodes_.capacity() && !budget.grow(nodes_growth_s_, grow_nodes)) {
      nodes_wanted_ = out_of_time = true;
      return -1;
    }
    nodes_.push_back({s, k, g, hv, wv, parent, false, hint != nullptr});
    const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size() - 1);
    // The index doubles at half full; when that does not fit before the stop it may fill to 7/8,
    // and then the search ends.
    if (2 * nodes_.size() > index_.size() &&
        !budget.grow(index_growth_s_, [&] { index_.grow(); }) &&
        8 * nodes_.size() > 7 * index_.size()) {
      out_of_time = true;
    }
    index_.set(index_.find(k), k, g, id);  // found again: the index may have grown
    push_open({g + wv, g, id});
    return id;
  };
  auto add_given = [&](const State& s, double g, std::uint32_t parent) {
    std::uint64_t storage = 0;
    return add(s, g, parent, graph.hint(s, storage));
  };
  std::int64_t chain = add_given(start, 0.0, kNoParent);
  for (const auto& [s, g] : seeds) {
    if (chain < 0) break;
    chain = add_given(s, g, static_cast<std::uint32_t>(chain));
  }

  std::uint32_t best = 0;  // the node closest to the goal, for a partial plan
  std::int64_t goal_node = -1;
  // Weighted A* pops a plan only once no state has a smaller g + w, and near a goal h undercounts
  // (the last turn and the closing steps), which is most of its expansions. The cheapest plan
  // queued so far is within epsilon of optimal as soon as its cost is within epsilon of the lower
  // bound, which is checked when a cheaper plan is queued and then at intervals of a quarter of
  // OPEN's size. A goal that proves no bound takes the first plan queued.
  const bool proves_bound = std::isfinite(goal.bound(epsilon));
  const bool stop_within_bound =
      limits.stop_once_proven && goal.may_stop_early && (!proves_bound || epsilon > 1.0);
  std::int64_t queued_plan = -1;
  double queued_plan_cost = kInf;
  std::size_t next_bound_check = 0;
  const double min_step = graph.min_step_cost();
  while (!open_.empty()) {
    if (queued_plan >= 0 && !proves_bound) {
      goal_node = queued_plan;
      break;
    }
    if (queued_plan >= 0 && out.expansions >= next_bound_check) {
      if (queued_plan_cost <= epsilon * lower_bound(queued_plan_cost)) {
        goal_node = queued_plan;
        break;
      }
      next_bound_check = out.expansions + std::max<std::size_t>(64, open_.size() / 4);
    }
    if (out_of_time || budget.past_stop()) {
      out.deadline_hit = true;
      break;
    }
    if (limits.max_expansions > 0 && limits.spent && *limits.spent >= limits.max_expansions) {
      out.deadline_hit = true;
      out.reason = "expansion budget (" + std::to_string(limits.max_expansions) +
                   ") spent before a complete plan; returning the best partial plan";
      break;
    }
    if (limits.expansion_cap > 0 && out.expansions >= limits.expansion_cap) {
      out.reason = "expansion cap (" + std::to_string(limits.expansion_cap) + ") reached";
      break;
    }
    if (nodes_.size() > limits.max_states) {
      out.reason = "memory bound reached (" + std::to_string(limits.max_states) + " states)";
      break;
    }
    const OpenEntry top = open_.pop();
    if (top.id & kGoalEntry) {
      // A whole plan is the cheapest thing left: done. Queuing plans instead of stopping at the
      // first state that passes the goal test keeps epsilon = 1 optimal, since closing steps
      // differ in cost.
      goal_node = static_cast<std::int64_t>(top.id & ~kGoalEntry);
      break;
    }
    const std::uint32_t id = static_cast<std::uint32_t>(top.id);
    Node& n = nodes_[id];
    if (n.closed || top.f > n.g + n.w + 1e-12) continue;  // stale entry
    n.closed = true;
    index_.find(n.key).closed = true;
    ++out.expansions;
    if (limits.spent) ++*limits.spent;
    if (n.h < nodes_[best].h || (n.h == nodes_[best].h && n.g < nodes_[best].g)) best = id;
    double closing_cost = 0;
    if (goal.close(n.state, nullptr, closing_cost) && n.g + closing_cost < incumbent_cost) {
      push_open({n.g + closing_cost, n.g + closing_cost, kGoalEntry | id});
      if (stop_within_bound && n.g + closing_cost < queued_plan_cost) {
        queued_plan = id;
        queued_plan_cost = n.g + closing_cost;
        next_bound_check = out.expansions;  // at the next turn of the loop
      }
    }
    const double g = n.g;
    // A successor whose state is already as cheap as this step could make it, or already
    // expanded under weighted A* (no re-expansions), is skipped before the graph checks it.
    auto skip = [&](const Key& key) {
      const auto& known = index_.find(key);
      if (!index_.live(known)) return false;
      if (known.g <= g + min_step) return true;
      if (known.closed && epsilon > 1.0) {
        dropped_min_ = std::min(dropped_min_, g + min_step + nodes_[known.id].h);
        return true;
      }
      return false;
    };
    auto prefetch = [&](const Key& key) {
      index_.prefetch(key);
    };
    // A copy: adding successors may move the nodes.
    const Node here = n;
    graph.expand(
        here, skip,
        [&](const State& next, double cost, const std::uint64_t* hint) {
          add(next, g + cost, id, hint);
        },
        prefetch);
  }
  out.states = nodes_.size();
  // Out of time before even the start was stored: nothing was searched, nothing is proven.
  if (nodes_.empty() && out_of_time) out.deadline_hit = true;
  if (goal_node >= 0) {
    out.end = SearchEnd::Found;
    out.node = static_cast<std::uint32_t>(goal_node);
  } else if ((out.deadline_hit || !out.reason.empty()) && !nodes_.empty()) {
    out.end = SearchEnd::Partial;
    out.node = best;
  }
  return out;
}

}  // namespace stepmap::planner
