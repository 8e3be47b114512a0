#pragma once
// A heading-aware lower bound on a plan's cost to the goal: a backward Dijkstra over a coarse
// relaxation of the planner's lattice, whose states are (block of m x m lattice cells, foot placed
// last, heading bin).
//
// Why: the distance field knows the walls but not the heading, and the free-space table knows the
// heading but not the walls. Where walls force the robot to turn (a zig-zag through gaps, a
// detour round a box), each turn costs steps that neither sees, and on a cluttered map the two
// together bound only a small part of the cost (docs/PERFORMANCE.md, "the heading field"). Here
// the turns are counted exactly and the positions relaxed.
//
// The relaxation (the planner builds the moves, planner/heuristic.cpp): a state stands for every
// lattice pose of that foot in the block, at the bin's heading. A move is a library step from that
// foot, with its lattice cost, landing the other foot at the step's exact lattice offset from any
// point of the block: so on each of the (up to four; one when m = 1) blocks that offset can reach.
// A block is open when one of its lattice points lies on a standable cell (a sole centre must).
// Walls: positions alone would let a move jump a thin wall that a real step's legs may not
// straddle, so each block keeps the range of the distance field's values at those points, and a
// move is taken only where the two blocks' ranges come within the move's max_gap (a real step
// between them would otherwise prove the field wrong). Swings and step heights are forgotten.
// The goal states are those within the goal tolerance of their goal foot, at cost 0. Every step
// of the real search between lattice states is then a move here at its own cost, so the
// distances are a lower bound on the cost to go (admissible)
// and, being shortest paths over a superset of the search's edges, consistent with them.
//
// Settled lazily like the distance field: seeding is cheap and `settle` runs the Dijkstra out to
// a cost. Below the frontier F every state's distance is final; beyond it F bounds every state
// not yet reached, so value() = min(H, F) is admissible and as consistent as H.
#include <cstdint>
#include <limits>
#include <vector>

namespace stepmap::planner {

// A relaxed step from a state at some heading bin: to the block (bx + di, by + dj), bin `to_bin`.
// `max_gap`: the largest difference of distance-field values a real step of this move can show
// between its two sole centres (DistanceField::max_value_difference of the step's length).
struct HeadingMove {
  std::int32_t di = 0, dj = 0;
  std::uint32_t to_bin = 0;
  double cost = 0;
  double max_gap = 0;
};

class HeadingField {
 public:
  // The least and largest distance-field value over a block's standable cells of finite value;
  // a block with none (lo > hi, as made) is closed.
  struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
  };
  // A field over blocks_x x blocks_y blocks and `bins` headings. ranges[bx + by blocks_x]: each
  // block's Range. moves[b]: the relaxed steps from bin b (each costs at least `min_cost` > 0,
  // which is the Dijkstra's bucket width). No goal yet: every value is +inf.
  void reset(std::uint32_t blocks_x, std::uint32_t blocks_y, std::uint32_t bins,
             std::vector<Range> ranges, const std::vector<std::vector<HeadingMove>>& moves,
             double min_cost);
  // A goal state: distance 0 (ignored where its block is not open).
  void seed(std::uint32_t bx, std::uint32_t by, std::uint32_t bin);
  // Runs the Dijkstra on until every state nearer the goal than `limit` is final (+inf: to the
  // end).
  void settle(double limit);
  // Settles `state`, then on to 1.5 times its distance plus two cheapest steps (where a search
  // from there looks, as the distance field's settle_around); unreachable: to the end.
  void settle_around(std::uint32_t state);
  // Every state nearer the goal than this is final; +inf once the field is complete.
  double frontier() const;
  // min(H, frontier): a lower bound on the cost from any pose of the state to a goal pose.
  double value(std::uint32_t state) const {
    const double h = dist_[state];
    const double f = frontier();
    return h < f ? h : f;
  }
  std::uint32_t state(std::uint32_t bx, std::uint32_t by, std::uint32_t bin) const {
    return (by * blocks_x_ + bx) * bins_ + bin;
  }
  std::uint32_t blocks_x() const { return blocks_x_; }
  std::uint32_t blocks_y() const { return blocks_y_; }
  std::uint32_t bins() const { return bins_; }
  bool empty() const { return dist_.empty(); }

 private:
  void push(double d, std::uint32_t state);
  // Settles the lowest bucket still queued; false when none is.
  bool settle_next_bucket();

  std::uint32_t blocks_x_ = 0, blocks_y_ = 0, bins_ = 0;
  // The moves reversed, per landing bin: the source block is the landing's minus (di, dj), and
  // as flat offsets (the block's index, the state's) for blocks at least margin_ from the edge.
  struct ReverseMove {
    std::int32_t di, dj;
    std::int64_t block_offset, state_offset;
    double cost, max_gap;
  };
  std::vector<std::vector<ReverseMove>> reverse_;
  long margin_ = 0;
  std::vector<Range> range_;  // per block
  std::vector<double> dist_;
  double width_ = 1;  // bucket width [cost]
  std::vector<std::vector<std::pair<double, std::uint32_t>>> buckets_;
  std::size_t next_bucket_ = 0;
  std::size_t queued_ = 0;  // entries in the buckets at or after next_bucket_
};

}  // namespace stepmap::planner
