// The heuristic: the distance field, the free-space table and the heading field composed into a
// proven lower bound, with their settling and reseeding.
#include "stepmap/planner/planner_core.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "stepmap/planner/lattice_keys.h"

namespace stepmap::planner {

using namespace lattice;

double PlannerCore::steps_to_pose_lower_bound(double distance, double turn, bool same_foot) const {
  // Each step moves the last-placed foot's heading by at most max_turn_. To a pose of the same
  // foot: two steps move that foot at most reach2_, and any move at all takes two. To a pose of
  // the other foot: at least one step, the first placing it within reach_. Rounding the counts up
  // to whole steps of the right parity would be tighter, but flat over wide regions, and a search
  // on such plateaus wanders (thousands of expansions for a detour): they stay fractional.
  const double by_turn = max_turn_ > 0 ? turn / max_turn_ : 0.0;
  double n = 0;
  if (same_foot) {
    n = std::max(2.0 * distance / reach2_, by_turn);
    if (distance > 1e-9 || turn > 1e-9) n = std::max(n, 2.0);
  } else {
    n = std::max({1.0, 1.0 + 2.0 * std::max(0.0, distance - reach_) / reach2_, by_turn});
  }
  return options_.step_cost * n;
}

void PlannerCore::settle_heuristic(const Stance& s) {
  if (!has_goal_) return;  // no field yet
  const double t0 = clock_();
  field_.settle_around(s.left.x, s.left.y);
  field_.settle_around(s.right.x, s.right.y);
  if (options_.heading_heuristic) {
    reseed_heading();
    heading_.settle_around(heading_state(s.support, lattice_key(s.foot(s.support))));
  }
  upkeep_s_ += clock_() - t0;
}

void PlannerCore::settle_heuristic_fully() {
  if (!has_goal_) return;
  field_.settle(kInf);
  if (options_.heading_heuristic) {
    reseed_heading();
    heading_.settle(kInf);
  }
}

std::uint32_t PlannerCore::heading_state(Foot placed_last, std::uint64_t key) const {
  const long i = key_i(key) - heading_i0_, j = key_j(key) - heading_j0_;
  const long m = heading_m_;
  if (heading_.empty() || i < 0 || j < 0 || i >= long(heading_.blocks_x()) * m ||
      j >= long(heading_.blocks_y()) * m)
    return std::numeric_limits<std::uint32_t>::max();
  return heading_.state(static_cast<std::uint32_t>(i / m), static_cast<std::uint32_t>(j / m),
                        std::uint32_t(placed_last) * options_.heading_bins +
                            static_cast<std::uint32_t>((key >> 48) & 0x7FFF));
}

double PlannerCore::heading_value(Foot placed_last, std::uint64_t key) const {
  const std::uint32_t st = heading_state(placed_last, key);
  return st == std::numeric_limits<std::uint32_t>::max() ? -1.0 : heading_.value(st);
}

std::vector<HeadingField::Range> PlannerCore::heading_block_ranges(long m, std::uint32_t bx,
                                                                   std::uint32_t by) {
  const GridSpec& g = terrain_.primary_grid();
  const double q = options_.lattice_xy;
  // A state's sole centre stands on a standable cell: per block, the range of the distance
  // field's values over such cells that reach into it (settled everywhere first, so that the
  // ranges separate what walls separate), for the moves' wall test. A cell counts for every block
  // its square's bounding box in the lattice frame touches: a superset of the lattice points in it,
  // which only widens a range, and costs a pass over the map's cells rather than over its lattice
  // points, of which a large map has tens of millions. None of finite value: the block is closed
  // (no state there reaches the goal).
  field_.settle(kInf);
  std::vector<HeadingField::Range> ranges(std::size_t(bx) * by);
  // The cell's corners relative to its lower-left one, in lattice cells along u and v.
  const double side = g.resolution / q;
  const double du[4] = {0, lattice_cos_ * side, lattice_sin_ * side,
                        (lattice_cos_ + lattice_sin_) * side};
  const double dv[4] = {0, -lattice_sin_ * side, lattice_cos_ * side,
                        (lattice_cos_ - lattice_sin_) * side};
  const double du_lo = *std::min_element(du, du + 4), du_hi = *std::max_element(du, du + 4);
  const double dv_lo = *std::min_element(dv, dv + 4), dv_hi = *std::max_element(dv, dv + 4);
  for (std::uint32_t cj = 0; cj < g.height; ++cj) {
    for (std::uint32_t ci = 0; ci < g.width; ++ci) {
      if (!terrain_.standable_cell(ci, cj)) continue;
      const double d = field_.cell_value(ci, cj);
      if (!std::isfinite(d)) continue;
      const FootPose corner =
          to_lattice_frame({g.x0 + ci * g.resolution, g.y0 + cj * g.resolution, 0});
      const double u = corner.x / q, v = corner.y / q - lattice_row_offset_;
      // The lattice points inside that box (its edges included, a hair wider).
      const long i_lo = std::lround(std::ceil(u + du_lo - 1e-9)) - heading_i0_;
      const long i_hi = std::lround(std::floor(u + du_hi + 1e-9)) - heading_i0_;
      const long j_lo = std::lround(std::ceil(v + dv_lo - 1e-9)) - heading_j0_;
      const long j_hi = std::lround(std::floor(v + dv_hi + 1e-9)) - heading_j0_;
      if (i_hi < i_lo || j_hi < j_lo) continue;
      for (long bj = std::max(0l, floor_div(j_lo, m));
           bj <= std::min(long(by) - 1, floor_div(j_hi, m)); ++bj) {
        for (long bi = std::max(0l, floor_div(i_lo, m));
             bi <= std::min(long(bx) - 1, floor_div(i_hi, m)); ++bi) {
          HeadingField::Range& r = ranges[std::size_t(bj) * bx + std::size_t(bi)];
          r.lo = std::min(r.lo, d);
          r.hi = std::max(r.hi, d);
        }
      }
    }
  }
  return ranges;
}

std::vector<std::vector<HeadingMove>> PlannerCore::heading_moves(long m, double& min_cost) const {
  const std::uint32_t bins = options_.heading_bins;
  const double q = options_.lattice_xy;
  // The field's headings are (foot placed last, bin): support * bins + b. Keeping the foot makes
  // the relaxed robot alternate its feet as the real one does; without it, it walks sideways
  // through every gap at a stance width a step, never turning, and bounds far below the real
  // cost (docs/PERFORMANCE.md, "the heading field"). Each lattice step from bin b moves the
  // sole centre by its exact offset of (di, dj) cells: from the m x m points of a block it lands
  // in one or two blocks along each axis (one when m = 1: then the relaxation keeps the
  // positions exactly).
  std::vector<std::vector<HeadingMove>> moves(2 * bins);
  const std::size_t n = robot_.steps.size();
  min_cost = kInf;
  for (const Foot support : {Foot::Left, Foot::Right}) {
    for (std::uint32_t b = 0; b < bins; ++b) {
      std::vector<HeadingMove>& out = moves[std::size_t(support) * bins + b];
      const std::uint32_t landing_base = std::uint32_t(other(support)) * bins;
      const LatticeStep* steps = &lattice_steps_[(std::size_t(support) * bins + b) * n];
      for (std::size_t s = 0; s < n; ++s) {
        const LatticeStep& st = steps[s];
        if (!st.ok) continue;
        min_cost = std::min(min_cost, st.cost);
        const double max_gap =
            field_.max_value_difference(q * std::hypot(double(st.di), double(st.dj)) + 1e-9);
        for (long dj = floor_div(st.dj, m); dj <= floor_div(st.dj + m - 1, m); ++dj) {
          for (long di = floor_div(st.di, m); di <= floor_div(st.di + m - 1, m); ++di) {
            out.push_back(
                {std::int32_t(di), std::int32_t(dj), landing_base + st.bin, st.cost, max_gap});
          }
        }
      }
    }
  }
  for (std::vector<HeadingMove>& out : moves) {
    std::sort(out.begin(), out.end(), [](const HeadingMove& a, const HeadingMove& c) {
      return std::tie(a.di, a.dj, a.to_bin, a.cost) < std::tie(c.di, c.dj, c.to_bin, c.cost);
    });
    // One move per (block offset, landing bin): the cheapest cost and the widest gap of any
    // step that makes it (a superset of each, so still a relaxation).
    std::vector<HeadingMove> merged;
    for (const HeadingMove& mv : out) {
      if (!merged.empty() && merged.back().di == mv.di && merged.back().dj == mv.dj &&
          merged.back().to_bin == mv.to_bin) {
        merged.back().max_gap = std::max(merged.back().max_gap, mv.max_gap);
      } else {
        merged.push_back(mv);  // sorted: the cheapest comes first
      }
    }
    out = std::move(merged);
  }
  if (!std::isfinite(min_cost)) min_cost = options_.step_cost;
  return moves;
}

void PlannerCore::reseed_heading() {
  if (!heading_stale_ || !has_goal_) return;
  const GridSpec& g = terrain_.primary_grid();
  const std::uint32_t bins = options_.heading_bins;
  const double q = options_.lattice_xy;
  // The blocks are squares of m x m lattice cells in the lattice's own frame (the map's, or with
  // the table the goal's), over the map's bounding box there: a state's block is then its lattice
  // indices divided by m, and a step's offset is a whole number of cells.
  double u_lo = kInf, u_hi = -kInf, v_lo = kInf, v_hi = -kInf;
  for (const double x : {g.x0, g.x0 + g.width * g.resolution}) {
    for (const double y : {g.y0, g.y0 + g.height * g.resolution}) {
      const FootPose l = to_lattice_frame({x, y, 0});
      u_lo = std::min(u_lo, l.x);
      u_hi = std::max(u_hi, l.x);
      v_lo = std::min(v_lo, l.y);
      v_hi = std::max(v_hi, l.y);
    }
  }
  heading_i0_ = std::lround(std::floor(u_lo / q)) - 1;
  heading_j0_ = std::lround(std::floor(v_lo / q - lattice_row_offset_)) - 1;
  const long ni = std::lround(std::ceil(u_hi / q)) + 1 - heading_i0_ + 1;
  const long nj = std::lround(std::ceil(v_hi / q - lattice_row_offset_)) + 1 - heading_j0_ + 1;
  long m = std::max(1l, std::lround(options_.heading_cell / q));
  auto blocks = [&](long mm) {
    return double((ni + mm - 1) / mm) * double((nj + mm - 1) / mm);
  };
  while (blocks(m) * 2 * bins > double(options_.heading_max_states)) ++m;
  heading_m_ = static_cast<std::uint32_t>(m);
  const std::uint32_t bx = static_cast<std::uint32_t>((ni + m - 1) / m);
  const std::uint32_t by = static_cast<std::uint32_t>((nj + m - 1) / m);
  double min_cost = 0;
  const std::vector<std::vector<HeadingMove>> moves = heading_moves(m, min_cost);
  heading_.reset(bx, by, 2 * bins, heading_block_ranges(m, bx, by), moves, min_cost);
  // The goal states: a lattice foot within the goal tolerance of its goal foot (the goal test's
  // first half), at cost 0.
  const double tol = options_.goal_tolerance_xy + 1e-9;
  for (const Foot f : {Foot::Left, Foot::Right}) {
    const FootPose& gf = goal_.foot(f);
    const FootPose l = to_lattice_frame(gf);
    const long i_lo = std::lround(std::floor((l.x - tol) / q)) - 1;
    const long i_hi = std::lround(std::ceil((l.x + tol) / q)) + 1;
    const long j_lo = std::lround(std::floor((l.y - tol) / q - lattice_row_offset_)) - 1;
    const long j_hi = std::lround(std::ceil((l.y + tol) / q - lattice_row_offset_)) + 1;
    for (std::uint32_t b = 0; b < bins; ++b) {
      if (std::abs(wrap_angle(bin_theta_[b] - gf.theta)) > options_.goal_tolerance_theta + 1e-9)
        continue;
      for (long j = j_lo; j <= j_hi; ++j) {
        for (long i = i_lo; i <= i_hi; ++i) {
          const double u = double(i) * q, v = (double(j) + lattice_row_offset_) * q;
          if (std::hypot(u - l.x, v - l.y) > tol) continue;
          const long bi = i - heading_i0_, bj = j - heading_j0_;
          if (bi < 0 || bj < 0 || bi >= ni || bj >= nj) continue;
          heading_.seed(std::uint32_t(bi / m), std::uint32_t(bj / m), std::uint32_t(f) * bins + b);
        }
      }
    }
  }
  heading_stale_ = false;
}

double PlannerCore::h(const Stance& s) const {
  const FootPose& foot = s.foot(s.support);
  if (on_lattice(foot)) return h_lattice(s, lattice_key(foot));
  // Off the lattice (a start or seed the goal's new frame left off it): the reach that allows for
  // rounding anywhere, and no table.
  return h_core(s, std::cos(foot.theta), std::sin(foot.theta), step_reach(), -1.0);
}

double PlannerCore::h_lattice(const Stance& s, std::uint64_t key) const {
  const std::size_t b = (key >> 48) & 0x7FFF;
  const double heading = heading_in_use() ? heading_value(s.support, key) : -1.0;
  if (!free_space_goal_) return h_core(s, bin_cos_[b], bin_sin_[b], step_reach(), heading);
  // A state on the goal-frame lattice gets the lattice's exact reach and the free-space table.
  const double table = free_space_->at(s.support, key_i(key), key_j(key), static_cast<long>(b));
  return h_core(s, bin_cos_[b], bin_sin_[b], lattice_reach_, std::max(table, heading));
}

double PlannerCore::h_core(const Stance& s, double c, double sn, const StepReach& reach,
                           double table) const {
  const Foot last = s.support;
  const FootPose& foot = s.foot(last);
  const double field = field_.lower_bound(foot.x, foot.y);
  if (!std::isfinite(field)) return kInf;
  // Step counts (free_space_cost.h): over the straight distance to the nearer goal sole, the
  // virtual midpoint's distance and the turn left, each consistent; and over the distance field's
  // (which sees walls). The field is a grid metric: between two sole centres a step apart, L <= R1
  // (a segment no wall crosses: the legs' test), its bound changes by at most 1.06 L plus four
  // cells (the octile path along the segment's cells over the grid factor, and a cell at each
  // end). Counted over that, it stays consistent too, so weighted A* keeps its bound without
  // re-expansions. The larger of those and the free-space table where it applies (`table`, < 0
  // where not).
  auto dist2 = [](double dx, double dy) {
    return dx * dx + dy * dy;
  };
  const double straight =
      std::sqrt(std::min(dist2(foot.x - goal_.left.x, foot.y - goal_.left.y),
                         dist2(foot.x - goal_.right.x, foot.y - goal_.right.y)));
  const double turn = std::abs(wrap_angle(foot.theta - goal_.foot(last).theta));
  const double cell = field_.resolution();
  const double by_field = options_.step_cost * std::max(0.0, field - options_.goal_tolerance_xy) /
                          (1.06 * reach.one + 4 * cell);
  // The virtual midpoint (virtual_midpoint(), with the heading's cosine and sine given).
  const double k = (last == Foot::Left ? 0.5 : -0.5) * robot_.stance_width;
  const double mx = foot.x + k * sn, my = foot.y - k * c;
  const double mid = std::sqrt(std::min(dist2(mx - goal_mid_[0].x, my - goal_mid_[0].y),
                                        dist2(mx - goal_mid_[1].x, my - goal_mid_[1].y)));
  return std::max(
      {steps_lower_bound_within(straight, mid, turn, step_costs(), reach, mid_tolerance_), by_field,
       table});
}

}  // namespace stepmap::planner
