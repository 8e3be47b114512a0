// WeightedAStar on small hand-made graphs, with no Terrain and no footsteps: an 8-connected grid
// with walls and varying step costs, against Dijkstra's exact costs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "stepmap/planner/growth_budget.h"
#include "stepmap/planner/weighted_astar.h"

namespace stepmap::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Cell {
  int x = 0, y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
};
struct CellHash {
  std::size_t operator()(std::uint64_t k) const { return k * 0x9E3779B97F4A7C15ull >> 7; }
};

// W x H cells, a fraction of them walls; a step to a neighbour costs its length times the
// landing cell's weight (1 to 3).
struct Grid {
  int w = 0, h = 0;
  std::vector<std::uint8_t> wall;
  std::vector<double> weight;
  std::size_t expanded = 0;

  static Grid random(int w, int h, double walls, unsigned seed) {
    Grid g{w, h, std::vector<std::uint8_t>(std::size_t(w * h)),
           std::vector<double>(std::size_t(w * h))};
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t i = 0; i < g.wall.size(); ++i) {
      g.wall[i] = u(rng) < walls;
      g.weight[i] = 1 + 2 * u(rng);
    }
    return g;
  }
  bool free(int x, int y) const {
    return x >= 0 && y >= 0 && x < w && y < h && !wall[std::size_t(y * w + x)];
  }
  double step(const Cell& a, const Cell& b) const {
    return std::hypot(a.x - b.x, a.y - b.y) * weight[std::size_t(b.y * w + b.x)];
  }

  // The graph WeightedAStar asks for.
  std::uint64_t key(const Cell& c, const std::uint64_t*) const {
    return std::uint64_t(c.y) * std::uint64_t(w) + std::uint64_t(c.x);
  }
  const std::uint64_t* hint(const Cell&, std::uint64_t&) const { return nullptr; }
  double min_step_cost() const { return 1.0; }
  template <class Node, class Skip, class Visit, class Prefetch>
  void expand(const Node& n, Skip&& skip, Visit&& visit, Prefetch&& prefetch) {
    ++expanded;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Cell next{n.state.x + dx, n.state.y + dy};
        if ((dx == 0 && dy == 0) || !free(next.x, next.y)) continue;
        prefetch(key(next, nullptr));
        if (skip(key(next, nullptr))) continue;
        visit(next, step(n.state, next), nullptr);
      }
    }
  }

  // Dijkstra from `from`: every cell's cost.
  std::vector<double> costs_from(const Cell& from) const {
    std::vector<double> d(wall.size(), kInf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[std::size_t(from.y * w + from.x)] = 0;
    q.push({0, from.y * w + from.x});
    while (!q.empty()) {
      const auto [c, i] = q.top();
      q.pop();
      if (c > d[std::size_t(i)]) continue;
      const Cell a{i % w, i / w};
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Cell b{a.x + dx, a.y + dy};
          if ((dx == 0 && dy == 0) || !free(b.x, b.y)) continue;
          const double nc = c + step(a, b);
          if (nc < d[std::size_t(b.y * w + b.x)]) {
            d[std::size_t(b.y * w + b.x)] = nc;
            q.push({nc, b.y * w + b.x});
          }
        }
      }
    }
    return d;
  }
};

// The goal cell; h the straight distance (every step costs at least its length): admissible and
// consistent.
struct CellGoal {
  Cell at;
  bool may_stop_early = true;
  void estimate(const Cell& s, const std::uint64_t*, double epsilon, double& h, double& w) const {
    h = std::hypot(s.x - at.x, s.y - at.y);
    w = epsilon * h;
  }
  bool close(const Cell& s, std::vector<Cell>*, double& cost) const {
    cost = 0;
    return s == at;
  }
  double bound(double epsilon) const { return epsilon; }
};

using Search = WeightedAStar<Cell, std::uint64_t, CellHash>;

double path_cost(const Search& search, const Grid& g, std::uint32_t node) {
  const std::vector<std::uint32_t> path = search.path_to(node);
  double c = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Cell& a = search.node(path[k - 1]).state;
    const Cell& b = search.node(path[k]).state;
    EXPECT_LE(std::abs(a.x - b.x), 1);
    EXPECT_LE(std::abs(a.y - b.y), 1);
    EXPECT_TRUE(g.free(b.x, b.y));
    c += g.step(a, b);
  }
  return c;
}

struct StillClock {
  Clock clock = [] {
    return 0.0;
  };
};

TEST(WeightedAStar, OptimalAtEpsilonOneAgainstDijkstra) {
  Search search;  // one search object: its tables are reused from run to run
  StillClock t;
  int found = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Grid g = Grid::random(40, 30, 0.25, seed);
    const Cell start{1, 1}, goal{38, 28};
    g.wall[std::size_t(start.y * g.w + start.x)] = g.wall[std::size_t(goal.y * g.w + goal.x)] = 0;
    const double truth = g.costs_from(start)[std::size_t(goal.y * g.w + goal.x)];
    SearchLimits limits;  // epsilon 1
    const SearchOutcome r =
        search.run(g, CellGoal{goal}, start, {}, limits, GrowthBudget(t.clock, 0, kInf));
    if (!std::isfinite(truth)) {
      EXPECT_EQ(r.end, SearchEnd::Exhausted) << seed;
      EXPECT_FALSE(r.deadline_hit);
      continue;
    }
    ++found;
    ASSERT_EQ(r.end, SearchEnd::Found) << seed;
    EXPECT_NEAR(search.node(r.node).g, truth, 1e-9) << seed;
    EXPECT_NEAR(path_cost(search, g, r.node), truth, 1e-9) << seed;
    EXPECT_EQ(r.expansions, g.expanded);
    g.expanded = 0;
  }
  EXPECT_GE(found, 10);  // most of these grids connect the corners
}

TEST(WeightedAStar, WeightedPlansStayWithinEpsilonAndTheLowerBoundHolds) {
  Search search;
  StillClock t;
  for (const double epsilon : {1.5, 3.0}) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      Grid g = Grid::random(60, 40, 0.2, 100 + seed);
      const Cell start{0, 0}, goal{59, 39};
      g.wall[0] = g.wall.back() = 0;
      const double truth = g.costs_from(start)[g.wall.size() - 1];
      if (!std::isfinite(truth)) continue;
      SearchLimits limits;
      limits.epsilon = epsilon;
      const SearchOutcome r =
          search.run(g, CellGoal{goal}, start, {}, limits, GrowthBudget(t.clock, 0, kInf));
      ASSERT_EQ(r.end, SearchEnd::Found);
      const double cost = search.node(r.node).g;
      EXPECT_LE(cost, epsilon * truth + 1e-9) << epsilon << " " << seed;
      EXPECT_GE(cost, truth - 1e-9);
      // The proven lower bound never exceeds the optimal cost.
      EXPECT_LE(search.lower_bound(cost), truth + 1e-9);
    }
  }
}

TEST(WeightedAStar, AnIncumbentNothingBeatsLeavesNothingToFind) {
  Search search;
  StillClock t;
  Grid g = Grid::random(30, 30, 0.0, 7);
  const double truth = g.costs_from({0, 0})[g.wall.size() - 1];
  SearchLimits limits;
  limits.incumbent_cost = truth;  // a plan must cost less than this
  const SearchOutcome r =
      search.run(g, CellGoal{{29, 29}}, {0, 0}, {}, limits, GrowthBudget(t.clock, 0, kInf));
  EXPECT_EQ(r.end, SearchEnd::Exhausted);
  limits.incumbent_cost = truth + 1e-6;
  EXPECT_EQ(
      search.run(g, CellGoal{{29, 29}}, {0, 0}, {}, limits, GrowthBudget(t.clock, 0, kInf)).end,
      SearchEnd::Found);
}

TEST(WeightedAStar, SeedsAreAChainFromTheStart) {
  Search search;
  StillClock t;
  Grid g = Grid::random(20, 20, 0.0, 3);
  const std::vector<std::pair<Cell, double>> seeds = {
      {{1, 1}, g.step({0, 0}, {1, 1})}, {{2, 2}, g.step({0, 0}, {1, 1}) + g.step({1, 1}, {2, 2})}};
  const SearchOutcome r = search.run(g, CellGoal{{2, 2}}, {0, 0}, seeds, SearchLimits{},
                                     GrowthBudget(t.clock, 0, kInf));
  ASSERT_EQ(r.end, SearchEnd::Found);
  const std::vector<std::uint32_t> path = search.path_to(r.node);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(search.node(path[1]).state, (Cell{1, 1}));
}

TEST(WeightedAStar, TheDeadlineEndsTheSearchWithTheNodeNearestTheGoal) {
  Search search;
  double now = 0;
  const Clock clock = [&] {
    return now += 1e-3;
  };  // a millisecond per look at the clock
  Grid g = Grid::random(200, 200, 0.1, 11);
  g.wall[0] = 0;
  SearchLimits limits;
  const SearchOutcome r =
      search.run(g, CellGoal{{199, 199}}, {0, 0}, {}, limits, GrowthBudget(clock, now, 0.05));
  ASSERT_EQ(r.end, SearchEnd::Partial);
  EXPECT_TRUE(r.deadline_hit);
  EXPECT_LT(r.expansions, 100u);
  // The partial plan ends at the expanded node of least h.
  const double h_best =
      std::hypot(199 - search.node(r.node).state.x, 199 - search.node(r.node).state.y);
  for (std::uint32_t id = 0; id < search.states(); ++id) {
    if (!search.node(id).closed) continue;
    EXPECT_GE(search.node(id).h, h_best - 1e-9);
  }
}

TEST(WeightedAStar, TheBudgetOfExpansionsIsSharedAcrossSearches) {
  Search search;
  StillClock t;
  Grid g = Grid::random(100, 100, 0.0, 5);
  std::size_t spent = 0;
  SearchLimits limits;
  limits.max_expansions = 50;
  limits.spent = &spent;
  SearchOutcome r =
      search.run(g, CellGoal{{99, 99}}, {0, 0}, {}, limits, GrowthBudget(t.clock, 0, kInf));
  EXPECT_EQ(r.end, SearchEnd::Partial);
  EXPECT_EQ(r.expansions, 50u);
  EXPECT_EQ(spent, 50u);
  r = search.run(g, CellGoal{{99, 99}}, {0, 0}, {}, limits, GrowthBudget(t.clock, 0, kInf));
  EXPECT_EQ(r.end, SearchEnd::Partial);  // nothing left of the budget
  EXPECT_EQ(r.expansions, 0u);
  EXPECT_NE(r.reason.find("expansion budget"), std::string::npos);
  // A cap is this search's alone, and no deadline.
  limits = SearchLimits{};
  limits.expansion_cap = 20;
  r = search.run(g, CellGoal{{99, 99}}, {0, 0}, {}, limits, GrowthBudget(t.clock, 0, kInf));
  EXPECT_EQ(r.expansions, 20u);
  EXPECT_FALSE(r.deadline_hit);
}

TEST(WeightedAStar, TablesThatCannotGrowInTimeEndTheSearchUnproven) {
  // The clock stands still, but the stop is nearer than any growth is predicted to take: the
  // search cannot store even its start, and says so rather than claiming the goal unreachable.
  Search fresh;
  StillClock t;
  Grid g = Grid::random(10, 10, 0.0, 1);
  const SearchOutcome r =
      fresh.run(g, CellGoal{{9, 9}}, {0, 0}, {}, SearchLimits{}, GrowthBudget(t.clock, 0, 1e-4));
  EXPECT_EQ(r.end, SearchEnd::Exhausted);
  EXPECT_TRUE(r.deadline_hit);
  EXPECT_EQ(r.states, 0u);
  // With time to grow, the same search finds the plan, on tables that stay grown.
  EXPECT_EQ(
      fresh.run(g, CellGoal{{9, 9}}, {0, 0}, {}, SearchLimits{}, GrowthBudget(t.clock, 0, 1.0)).end,
      SearchEnd::Found);
}

TEST(GrowthBudget, GrowsOnlyWhatFitsAndTimesIt) {
  double now = 0;
  const Clock clock = [&] {
    return now;
  };
  const GrowthBudget budget(clock, 0, 1.0);
  double last = 0;
  bool grown = false;
  EXPECT_TRUE(budget.grow(last, [&] {
    grown = true;
    now += 0.1;  // the growth takes 100 ms
  }));
  EXPECT_TRUE(grown);
  EXPECT_DOUBLE_EQ(last, 0.1);
  now = 0.8;  // 0.8 + 2.5 * 0.1 > 1: the next doubling would end past the stop
  grown = false;
  EXPECT_FALSE(budget.grow(last, [&] { grown = true; }));
  EXPECT_FALSE(grown);
  EXPECT_FALSE(budget.past_stop());
  now = 1.01;
  EXPECT_TRUE(budget.past_stop());
  EXPECT_DOUBLE_EQ(budget.stop_at(), 1.0);
}

}  // namespace
}  // namespace stepmap::planner
