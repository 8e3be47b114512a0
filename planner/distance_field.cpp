#include "stepmap/planner/distance_field.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace stepmap::planner {

namespace {
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
// 16-connected moves (axis, diagonal, knight). A shortest path over them exceeds the Euclidean
// distance by at most this factor (1 / cos(13.28 degrees), the largest angle between a direction
// and the nearest two moves' cone); the 8-connected octile metric would lose up to 8.2 %.
constexpr double kGridFactor = 1.0275;
constexpr int kMoves = 16;
const int kDi[kMoves] = {1, -1, 0, 0, 1, 1, -1, -1, 2, 2, -2, -2, 1, 1, -1, -1};
const int kDj[kMoves] = {0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 2, -2, 2, -2};
double move_length(int k) {
  return k < 4 ? 1.0 : k < 8 ? M_SQRT2 : std::sqrt(5.0);
}

// Calls visit(neighbour, move) for each of c's 16 neighbours inside the grid.
template <class Visit>
void for_each_neighbour(const GridSpec& g, std::uint32_t c, Visit&& visit) {
  const long ci = c % g.width, cj = c / g.width;
  for (int k = 0; k < kMoves; ++k) {
    const long ni = ci + kDi[k], nj = cj + kDj[k];
    if (ni < 0 || nj < 0 || ni >= long(g.width) || nj >= long(g.height)) continue;
    visit(static_cast<std::uint32_t>(g.index(std::uint32_t(ni), std::uint32_t(nj))), k);
  }
}
}  // namespace

std::uint32_t DistanceField::cell_at(double x, double y) const {
  // Off the map is off the field, also where a coarse cell reaches past the map's edge.
  const double fi = std::floor((x - fine_.x0) / fine_.resolution);
  const double fj = std::floor((y - fine_.y0) / fine_.resolution);
  if (fi < 0 || fj < 0 || fi >= fine_.width || fj >= fine_.height) return kNone;
  return static_cast<std::uint32_t>(grid_.index(static_cast<std::uint32_t>(fi) / factor_,
                                                static_cast<std::uint32_t>(fj) / factor_));
}

void DistanceField::compute_walls(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0,
                                  std::uint32_t i1, std::uint32_t j1,
                                  std::vector<std::uint32_t>* flipped) {
  // Standability in the changed box grown by R/2, walls in the box grown by R/2 again (a wall
  // depends on standable cells within R/2).
  const long reach = static_cast<long>(std::ceil(wall_radius_ / fine_.resolution));
  auto clamp_i = [&](long v) {
    return static_cast<std::uint32_t>(std::clamp<long>(v, 0, fine_.width - 1));
  };
  auto clamp_j = [&](long v) {
    return static_cast<std::uint32_t>(std::clamp<long>(v, 0, fine_.height - 1));
  };
  for (std::uint32_t j = clamp_j(long(j0) - reach); j <= clamp_j(long(j1) + reach); ++j) {
    for (std::uint32_t i = clamp_i(long(i0) - reach); i <= clamp_i(long(i1) + reach); ++i) {
      standable_[fine_.index(i, j)] = terrain.standable_cell(i, j) ? 1 : 0;
    }
  }
  const double r2 = (wall_radius_ + 0.5 * fine_.resolution * M_SQRT2) / fine_.resolution;
  const std::uint32_t wi0 = clamp_i(long(i0) - 2 * reach), wi1 = clamp_i(long(i1) + 2 * reach);
  const std::uint32_t wj0 = clamp_j(long(j0) - 2 * reach), wj1 = clamp_j(long(j1) + 2 * reach);
  for (std::uint32_t j = wj0; j <= wj1; ++j) {
    for (std::uint32_t i = wi0; i <= wi1; ++i) {
      const std::size_t c = fine_.index(i, j);
      fine_wall_[c] = [&]() -> std::uint8_t {
        if (standable_[c]) return 0;
        if (!std::isfinite(terrain.obstacle_height_cell(i, j))) return 1;
        // Passable in principle: a wall only if no standable cell lies within R/2 (plus the cell
        // half-diagonal, since the point may be anywhere in the cell).
        for (long dj = -reach - 1; dj <= reach + 1; ++dj) {
          for (long di = -reach - 1; di <= reach + 1; ++di) {
            const long ni = long(i) + di, nj = long(j) + dj;
            if (ni < 0 || nj < 0 || ni >= long(fine_.width) || nj >= long(fine_.height)) continue;
            if (std::hypot(double(di), double(dj)) > r2) continue;
            if (standable_[fine_.index(std::uint32_t(ni), std::uint32_t(nj))]) return 0;
          }
        }
        return 1;
      }();
    }
  }
  // The field cells over the recomputed box: a wall only where all of their primary-grid cells
  // (those on the map) are.
  for (std::uint32_t cj = wj0 / factor_; cj <= wj1 / factor_; ++cj) {
    for (std::uint32_t ci = wi0 / factor_; ci <= wi1 / factor_; ++ci) {
      std::uint8_t wall = 1;
      for (std::uint32_t j = cj * factor_; wall && j < std::min(fine_.height, (cj + 1) * factor_);
           ++j) {
        for (std::uint32_t i = ci * factor_; i < std::min(fine_.width, (ci + 1) * factor_); ++i) {
          if (!fine_wall_[fine_.index(i, j)]) {
            wall = 0;
            break;
          }
        }
      }
      const std::size_t c = grid_.index(ci, cj);
      if (wall != wall_[c]) {
        wall_[c] = wall;
        if (flipped) flipped->push_back(static_cast<std::uint32_t>(c));
      }
    }
  }
}

void DistanceField::push(double d, std::uint32_t c) {
  const std::size_t b = static_cast<std::size_t>(d / grid_.resolution);
  if (b >= buckets_.size()) buckets_.resize(b + 1);
  buckets_[b].push_back({d, c});
  // A repair may reach a cell below the frontier: the Dijkstra goes back there.
  next_bucket_ = std::min(next_bucket_, b);
}

double DistanceField::frontier() const {
  return next_bucket_ >= buckets_.size() ? kInf
                                         : static_cast<double>(next_bucket_) * grid_.resolution;
}

void DistanceField::settle(double radius) {
  // Dijkstra over buckets one cell wide: no move is shorter than a cell, so the cells of one
  // bucket cannot shorten one another's paths and are final when it is reached (a binary heap
  // took three times as long on the lab's 160 k cells).
  const double r = grid_.resolution;
  // Away from the grid's edge (two cells: the knight moves) the neighbours need no checks.
  long delta[kMoves];
  double length[kMoves];
  for (int k = 0; k < kMoves; ++k) {
    delta[k] = kDj[k] * long(grid_.width) + kDi[k];
    length[k] = r * move_length(k);
  }
  auto relax = [&](double d, std::uint32_t c, std::uint32_t n, int k) {
    if (wall_[n]) return;
    const double nd = d + length[k];
    if (nd < dist_[n]) {
      dist_[n] = nd;
      parent_[n] = c;
      push(nd, n);
    }
  };
  while (next_bucket_ < buckets_.size() && static_cast<double>(next_bucket_) * r < radius) {
    const std::size_t b = next_bucket_;
    // A move of exactly one cell from a distance of exactly b cells may round back into bucket
    // b: it is read until it stays empty. `buckets_` may grow meanwhile: index it, and move the
    // bucket out first.
    while (!buckets_[b].empty()) {
      std::vector<std::pair<double, std::uint32_t>> cells = std::move(buckets_[b]);
      buckets_[b].clear();
      for (const auto& [d, c] : cells) {
        if (d != dist_[c]) continue;  // superseded, or reset by a repair
        ++cells_updated_;
        const std::uint32_t ci = c % grid_.width, cj = c / grid_.width;
        if (ci >= 2 && cj >= 2 && ci + 2 < grid_.width && cj + 2 < grid_.height) {
          for (int k = 0; k < kMoves; ++k)
            relax(d, c, static_cast<std::uint32_t>(long(c) + delta[k]), k);
        } else {
          for_each_neighbour(grid_, c, [&](std::uint32_t n, int k) { relax(d, c, n, k); });
        }
      }
    }
    next_bucket_ = b + 1;
  }
  if (next_bucket_ >= buckets_.size()) {  // complete: an empty queue reads as frontier +inf
    buckets_.clear();
    next_bucket_ = 0;
  }
}

void DistanceField::settle_around(double x, double y) {
  const std::uint32_t c = cell_at(x, y);
  if (c == kNone) return;  // off the map: lower_bound() is +inf there whatever is settled
  const double r = grid_.resolution;
  // Bucket by bucket until c is final or nothing is left (then c is unreachable).
  while (!buckets_.empty() && !(dist_[c] < frontier()))
    settle(static_cast<double>(next_bucket_ + 1) * r);
  if (std::isfinite(dist_[c])) settle(1.5 * dist_[c] + 1.0);
}

double DistanceField::value(std::uint32_t c) const {
  return std::min(dist_[c], frontier());
}

void DistanceField::build(const Terrain& terrain, const RobotModel& robot,
                          const std::vector<Vec2>& goals, std::uint32_t factor) {
  fine_ = terrain.primary_grid();
  factor_ = std::max(1u, factor);
  grid_ = {fine_.x0, fine_.y0, fine_.resolution * factor_, (fine_.width + factor_ - 1) / factor_,
           (fine_.height + factor_ - 1) / factor_};
  wall_radius_ = 0.5 * max_step_reach(robot);
  standable_.assign(fine_.cell_count(), 0);
  fine_wall_.assign(fine_.cell_count(), 1);
  wall_.assign(grid_.cell_count(), 1);
  compute_walls(terrain, 0, 0, fine_.width - 1, fine_.height - 1, nullptr);
  goals_ = goals;
  rebuild_distances();
}

void DistanceField::rebuild_distances() {
  dist_.assign(grid_.cell_count(), kInf);
  parent_.assign(grid_.cell_count(), kNone);
  sources_.clear();
  goal_slack_ = 0;
  cells_updated_ = 0;
  buckets_.clear();
  next_bucket_ = 0;
  for (const Vec2& g : goals_) {
    const std::uint32_t c = cell_at(g.x, g.y);
    if (c == kNone || wall_[c]) continue;
    dist_[c] = 0;
    sources_.push_back(c);
    push(0.0, c);
  }
  // Nothing is settled yet: settle() and settle_around() run the Dijkstra where it is needed.
}

void DistanceField::move_goal(const std::vector<Vec2>& goals) {
  if (goals_.size() == goals.size()) {
    double moved = 0;
    for (std::size_t k = 0; k < goals.size(); ++k) {
      moved = std::max(moved, std::hypot(goals[k].x - goals_[k].x, goals[k].y - goals_[k].y));
    }
    if (moved <= rebuild_after_m_) {
      // The field stays, for its own goals; bounds are lowered by how far the goal now is from
      // them.
      goal_slack_ = moved;
      cells_updated_ = 0;
      return;
    }
  }
  goals_ = goals;
  rebuild_distances();  // the wall layer does not depend on the goal and is kept
}

void DistanceField::update_cells(const Terrain& terrain, std::uint32_t i0, std::uint32_t j0,
                                 std::uint32_t i1, std::uint32_t j1) {
  cells_updated_ = 0;
  // The repair settles the field as far as it was settled before, no farther.
  const double settled = frontier();
  std::vector<std::uint32_t> flipped;
  compute_walls(terrain, i0, j0, i1, j1, &flipped);
  // Cells that became walls invalidate every cell whose shortest path ran through them (their
  // subtree in the parent forest); cells that opened up may shorten paths around them.
  std::vector<std::uint32_t> stack, reset;
  std::vector<std::uint32_t> opened;
  for (std::uint32_t c : flipped) (wall_[c] ? stack : opened).push_back(c);
  while (!stack.empty()) {
    const std::uint32_t c = stack.back();
    stack.pop_back();
    if (!std::isfinite(dist_[c]) && parent_[c] == kNone) continue;  // already reset
    dist_[c] = kInf;
    parent_[c] = kNone;
    reset.push_back(c);
    for_each_neighbour(grid_, c, [&](std::uint32_t n, int) {
      if (parent_[n] == c) stack.push_back(n);
    });
  }
  // Sources stay at zero unless walled over.
  for (std::uint32_t s : sources_) {
    if (!wall_[s] && dist_[s] != 0) {
      dist_[s] = 0;
      parent_[s] = kNone;
      push(0.0, s);
    }
  }
  // Every reset or opened cell takes the best of its neighbours' distances (settled or
  // tentative: each is the length of a path that avoids every wall), then propagates.
  const double r = grid_.resolution;
  auto seed = [&](std::uint32_t c) {
    if (wall_[c]) return;
    for_each_neighbour(grid_, c, [&](std::uint32_t n, int k) {
      if (wall_[n] || !std::isfinite(dist_[n])) return;
      const double nd = dist_[n] + r * move_length(k);
      if (nd < dist_[c]) {
        dist_[c] = nd;
        parent_[c] = n;
      }
    });
    if (std::isfinite(dist_[c])) push(dist_[c], c);
  };
  for (std::uint32_t c : reset) seed(c);
  for (std::uint32_t c : opened) seed(c);
  settle(settled);
}

double DistanceField::lower_bound(double x, double y) const {
  const std::uint32_t c = cell_at(x, y);
  if (c == kNone) return kInf;
  const double d = value(c);
  if (!std::isfinite(d)) return kInf;
  // From a point anywhere in this cell to a goal point anywhere in its cell: the cell-centre
  // distance less two cell diagonals (one at each end), and less the goal's move since the build.
  const double slack = 2.0 * grid_.resolution * M_SQRT2 + goal_slack_;
  return std::max(0.0, d / kGridFactor - slack);
}

double DistanceField::value_at(double x, double y) const {
  const std::uint32_t c = cell_at(x, y);
  return c == kNone ? std::numeric_limits<double>::quiet_NaN() : value(c);
}

double DistanceField::separation_from_values(double da, double db) const {
  if (std::isnan(da) || std::isnan(db)) return 0.0;  // off the map: nothing known
  if (!std::isfinite(db)) return 0.0;
  if (!std::isfinite(da)) return kInf;
  // The graph distance between the two cells is at least the difference of their distances to
  // the goal cells; it bounds the floor distance as lower_bound() does (grid factor, a cell
  // diagonal at each end). The goal's moves since the build shift both alike. Beyond the
  // frontier the values are capped, min(d, F), which only shrinks a difference of d.
  return std::max(0.0, (da - db) / kGridFactor - 2.0 * grid_.resolution * M_SQRT2);
}

double DistanceField::max_value_difference(double length) const {
  return kGridFactor * (length + 2.0 * grid_.resolution * M_SQRT2);
}

bool DistanceField::reachable(double x, double y) const {
  return std::isfinite(lower_bound(x, y));
}

}  // namespace stepmap::planner
