#include "stepmap/planner/terrain.h"

#include <algorithm>
#include <cmath>

namespace stepmap::planner {

namespace {

bool inside_grid(const GridSpec& g, std::span<const Vec2> region) {
  for (const Vec2& v : region) {
    if (v.x < g.x0 || v.y < g.y0 || v.x > g.x0 + g.width_m() || v.y > g.y0 + g.height_m())
      return false;
  }
  return true;
}

bool cell_of(const GridSpec& g, double x, double y, std::uint32_t& i, std::uint32_t& j) {
  const double fi = std::floor((x - g.x0) / g.resolution),
               fj = std::floor((y - g.y0) / g.resolution);
  if (fi < 0 || fj < 0 || fi >= g.width || fj >= g.height) return false;
  i = static_cast<std::uint32_t>(fi);
  j = static_cast<std::uint32_t>(fj);
  return true;
}

bool occupancy_free(std::int8_t v) {
  return v >= 0 && v < 50;
}

}  // namespace

Result<Terrain> Terrain::create(std::optional<OccupancyGrid> occupancy,
                                std::optional<HeightMap> heights, bool flat_obstacles) {
  if (!occupancy && !heights)
    return make_error("planning needs an occupancy grid, a height map, or both");
  if (occupancy) {
    STEPMAP_TRY(validate(occupancy->grid));
    if (occupancy->cells.size() != occupancy->grid.cell_count())
      return make_error("occupancy grid size mismatch");
  }
  if (heights) {
    STEPMAP_TRY(validate(heights->grid));
    if (heights->height.size() != heights->grid.cell_count())
      return make_error("height map size mismatch");
  }
  if (occupancy && heights) {
    const GridSpec &a = occupancy->grid, &b = heights->grid;
    if (a.width != b.width || a.height != b.height || std::abs(a.x0 - b.x0) > 1e-9 ||
        std::abs(a.y0 - b.y0) > 1e-9 || std::abs(a.resolution - b.resolution) > 1e-12) {
      return make_error("the occupancy grid (" + to_string(a) + ") and the height map (" +
                        to_string(b) + ") must share one GridSpec");
    }
  }
  Terrain t;
  t.occupancy_ = std::move(occupancy);
  t.heights_ = std::move(heights);
  t.flat_obstacles_ = flat_obstacles;
  const GridSpec& g = t.primary_grid();
  t.standable_.assign(g.cell_count(), 0);
  if (t.occupancy_) {
    const GridSpec& og = t.occupancy_->grid;
    t.blocked_row_words_ = (std::size_t(og.width) + 63) / 64;
    t.blocked_bits_.assign(t.blocked_row_words_ * og.height, 0);  // set by refresh() below
  }
  t.obstacle_.assign(g.cell_count(), std::numeric_limits<float>::infinity());
  t.refresh(0, 0, g.width - 1, g.height - 1);
  return t;
}

const GridSpec& Terrain::primary_grid() const {
  return occupancy_ ? occupancy_->grid : heights_->grid;
}

bool Terrain::inside_all(std::span<const Vec2> region) const {
  return (!occupancy_ || inside_grid(occupancy_->grid, region)) &&
         (!heights_ || inside_grid(heights_->grid, region));
}

Foothold Terrain::foothold(const FootPose& foot, const RobotModel& robot) const {
  // On an occupancy grid alone (no heights, no flat obstacles) a cell is free exactly where its H
  // is 0 and unpassable elsewhere, so where the clearance layer shows nothing above the floor
  // within the sole's half-diagonal, every cell under the sole is free: the exact coverage below
  // would say the same. Most footholds a search tries lie in open floor.
  if (!heights_ && !flat_obstacles_ && !clearance_.empty()) {
    constexpr double kAny = std::numeric_limits<double>::max();
    const double l = robot.foot_length, w = robot.foot_width;
    if (clear_within(foot.x, foot.y, 0.5 * std::sqrt(l * l + w * w), kAny))
      return {true, 0.0, nullptr};
    // A cell centre the layer shows strictly inside a disk inside the sole is a cell the sole
    // covers with positive area, and here every high cell is one it may not stand on. The disks:
    // the sole's inscribed one, and the two of the same radius at its ends, which together cover
    // the sole's length but for its corners (a foothold refused near an obstacle mostly has one
    // inside them, and is refused without the exact coverage).
    const double c = std::cos(foot.theta), s = std::sin(foot.theta);
    const double end = 0.5 * std::max(0.0, l - w);
    if (high_within(foot.x, foot.y, 0.5 * w) ||
        high_within(foot.x - c * end, foot.y - s * end, 0.5 * w) ||
        high_within(foot.x + c * end, foot.y + s * end, 0.5 * w))
      return {false, 0, "the foot is on an occupied or unknown cell"};
    // Nearer an obstacle: the sole is three squat rectangles along its length, each inside a
    // smaller disk (for HRP-2's 24 x 14 cm, 8.1 cm against the whole sole's 13.9 cm).
    const double third = robot.foot_length / 3;
    const double radius = 0.5 * std::sqrt(third * third + w * w);
    const double ux = c * third, uy = s * third;
    if (clear_within(foot.x - ux, foot.y - uy, radius, kAny) &&
        clear_within(foot.x, foot.y, radius, kAny) &&
        clear_within(foot.x + ux, foot.y + uy, radius, kAny))
      return {true, 0.0, nullptr};
  }
  const auto corners = foot_corners(foot, robot.foot_length, robot.foot_width);
  const std::span<const Vec2> sole(corners);
  if (!inside_all(sole)) return {false, 0, "the foot leaves the map"};
  if (occupancy_) {
    const bool free = for_each_covered_row(
        occupancy_->grid, sole, [&](std::uint32_t j, std::uint32_t i0, std::uint32_t i1) {
          return !any_blocked(j, i0, i1);
        });
    if (!free) return {false, 0, "the foot is on an occupied or unknown cell"};
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (heights_) {
    const bool known =
        for_each_covered_cell(heights_->grid, sole, [&](std::uint32_t i, std::uint32_t j) {
          const double h = heights_->at(i, j);
          if (!std::isfinite(h)) return false;
          lo = std::min(lo, h);
          hi = std::max(hi, h);
          return true;
        });
    if (!known) return {false, 0, "the foot is on a cell of unknown height"};
    if (hi - lo > robot.max_foothold_spread)
      return {false, hi, "the foothold is not flat enough", true};
    return {true, hi, nullptr};
  }
  return {true, 0.0, nullptr};
}

bool Terrain::exceeds(std::span<const Vec2> region, double limit) const {
  if (!inside_all(region)) return true;
  const ConvexShape shape(region);
  const Level& top = pyramid_.back();
  for (std::uint32_t bj = 0; bj < top.height; ++bj) {
    for (std::uint32_t bi = 0; bi < top.width; ++bi) {
      if (exceeds_block(shape, limit, pyramid_.size() - 1, bi, bj)) return true;
    }
  }
  return false;
}

bool Terrain::exceeds_block(const ConvexShape& region, double limit, std::size_t level,
                            std::uint32_t bi, std::uint32_t bj) const {
  const Level& l = pyramid_[level];
  if (!(l.max[std::size_t{bj} * l.width + bi] > limit)) return false;  // nothing too high in here
  const GridSpec& g = primary_grid();
  const double side = g.resolution * double(1u << level);
  const double x0 = g.x0 + bi * side, y0 = g.y0 + bj * side;
  if (!region.overlaps_box(x0, y0, x0 + side, y0 + side)) return false;
  if (level == 0) return true;
  const Level& below = pyramid_[level - 1];
  for (std::uint32_t dj = 0; dj < 2; ++dj) {
    for (std::uint32_t di = 0; di < 2; ++di) {
      const std::uint32_t ci = 2 * bi + di, cj = 2 * bj + dj;
      if (ci < below.width && cj < below.height && exceeds_block(region, limit, level - 1, ci, cj))
        return true;
    }
  }
  return false;
}

void Terrain::rebuild_pyramid() {
  const GridSpec& g = primary_grid();
  pyramid_.clear();
  pyramid_.push_back({g.width, g.height, obstacle_});
  while (pyramid_.back().width > 1 || pyramid_.back().height > 1) {
    const Level& prev = pyramid_.back();
    Level next{(prev.width + 1) / 2, (prev.height + 1) / 2, {}};
    next.max.assign(std::size_t{next.width} * next.height, -std::numeric_limits<float>::infinity());
    for (std::uint32_t j = 0; j < prev.height; ++j) {
      for (std::uint32_t i = 0; i < prev.width; ++i) {
        float& m = next.max[std::size_t{j / 2} * next.width + i / 2];
        m = std::max(m, prev.max[std::size_t{j} * prev.width + i]);
      }
    }
    pyramid_.push_back(std::move(next));
  }
}

bool Terrain::standable_at(double x, double y) const {
  std::uint32_t i = 0, j = 0;
  if (occupancy_) {
    if (!cell_of(occupancy_->grid, x, y, i, j) || !occupancy_free(occupancy_->at(i, j)))
      return false;
  }
  if (heights_) {
    if (!cell_of(heights_->grid, x, y, i, j) || !std::isfinite(heights_->at(i, j))) return false;
  }
  return true;
}

void Terrain::refresh(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1) {
  const GridSpec& g = primary_grid();
  i1 = std::min(i1, g.width - 1);
  j1 = std::min(j1, g.height - 1);
  for (std::uint32_t j = j0; j <= j1; ++j) {
    for (std::uint32_t i = i0; i <= i1; ++i) {
      standable_[g.index(i, j)] = compute_standable(i, j) ? 1 : 0;
      obstacle_[g.index(i, j)] = static_cast<float>(compute_obstacle_height(i, j));
    }
  }
  if (occupancy_) update_blocked_bits(i0, j0, i1, j1);  // the occupancy grid is the primary one
  rebuild_pyramid();  // a few ms on large maps; a map change is rarer than a plan
  if (!std::isnan(clearance_above_)) update_clearance(i0, j0, i1, j1);
}

namespace {

// The exact 1D squared distance transform (lower envelope of parabolas, after Felzenszwalb and
// Huttenlocher): out[q] = min_p (q - p)^2 + f[p], over n samples; v, z are scratch of n and n + 1.
void squared_distance_1d(const float* f, std::size_t n, float* out, std::vector<long>& v,
                         std::vector<double>& z) {
  constexpr double kBig = 1e30;
  v.resize(n);
  z.resize(n + 1);
  long k = -1;
  for (long q = 0; q < long(n); ++q) {
    if (!(f[q] < kBig)) continue;  // no source here
    double s = -kBig;
    while (k >= 0) {
      const long p = v[std::size_t(k)];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * double(q - p));
      if (s > z[std::size_t(k)]) break;
      --k;
    }
    ++k;
    v[std::size_t(k)] = q;
    z[std::size_t(k)] = k == 0 ? -kBig : s;
    z[std::size_t(k) + 1] = kBig;
  }
  if (k < 0) {
    std::fill(out, out + n, static_cast<float>(kBig));
    return;
  }
  long m = 0;
  for (long q = 0; q < long(n); ++q) {
    while (z[std::size_t(m) + 1] < double(q)) ++m;
    const long p = v[std::size_t(m)];
    out[q] = static_cast<float>(double(q - p) * double(q - p) + f[p]);
  }
}

}  // namespace

void Terrain::set_clearance_threshold(double above_floor) {
  clearance_above_ = above_floor;
  const GridSpec& g = primary_grid();
  clearance_.assign(g.cell_count(), 0.0f);
  lowest_ = std::numeric_limits<double>::quiet_NaN();  // forces the whole grid
  update_clearance(0, 0, g.width - 1, g.height - 1);
}

void Terrain::update_clearance(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                               std::uint32_t j1) {
  const GridSpec& g = primary_grid();
  double lowest = std::numeric_limits<double>::infinity();
  for (const float h : obstacle_) {
    if (std::isfinite(h)) lowest = std::min(lowest, double(h));
  }
  if (!std::isfinite(lowest)) lowest = 0;  // nothing passable: every cell counts as high
  if (lowest != lowest_) {                 // the threshold moved: all of it (NaN: the first build)
    i0 = j0 = 0;
    i1 = g.width - 1;
    j1 = g.height - 1;
  }
  lowest_ = lowest;
  clearance_limit_ = lowest + clearance_above_;
  const long cap = static_cast<long>(std::ceil(kClearanceCap / g.resolution)) + 1;
  // Cells within the cap of the box change; the sources that can reach them lie within the cap
  // of those.
  auto clip = [](long v, long hi) {
    return std::clamp<long>(v, 0, hi);
  };
  const long ri0 = clip(long(i0) - cap, long(g.width) - 1),
             ri1 = clip(long(i1) + cap, long(g.width) - 1);
  const long rj0 = clip(long(j0) - cap, long(g.height) - 1),
             rj1 = clip(long(j1) + cap, long(g.height) - 1);
  const long wi0 = clip(ri0 - cap, long(g.width) - 1), wi1 = clip(ri1 + cap, long(g.width) - 1);
  const long wj0 = clip(rj0 - cap, long(g.height) - 1), wj1 = clip(rj1 + cap, long(g.height) - 1);
  const std::size_t w = std::size_t(wi1 - wi0 + 1), h = std::size_t(wj1 - wj0 + 1);
  std::vector<float> d(w * h), col(h), out(std::max(w, h));
  std::vector<long> v;
  std::vector<double> z;
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const double hv =
          obstacle_[g.index(std::uint32_t(wi0 + long(x)), std::uint32_t(wj0 + long(y)))];
      d[y * w + x] = hv > clearance_limit_ ? 0.0f : 1e30f;
    }
  }
  for (std::size_t x = 0; x < w; ++x) {  // columns
    for (std::size_t y = 0; y < h; ++y) col[y] = d[y * w + x];
    squared_distance_1d(col.data(), h, out.data(), v, z);
    for (std::size_t y = 0; y < h; ++y) d[y * w + x] = out[y];
  }
  for (std::size_t y = 0; y < h; ++y) {  // rows
    squared_distance_1d(&d[y * w], w, out.data(), v, z);
    std::copy(out.begin(), out.begin() + long(w), d.begin() + long(y * w));
  }
  const float capped = static_cast<float>(kClearanceCap);
  for (long j = rj0; j <= rj1; ++j) {
    for (long i = ri0; i <= ri1; ++i) {
      const float sq = d[std::size_t(j - wj0) * w + std::size_t(i - wi0)];
      clearance_[g.index(std::uint32_t(i), std::uint32_t(j))] =
          std::min(capped, static_cast<float>(std::sqrt(double(sq)) * g.resolution));
    }
  }
}

bool Terrain::clear_within(double x, double y, double radius, double limit) const {
  if (clearance_.empty() || limit < clearance_limit_) return false;
  const GridSpec& g = primary_grid();
  if (x - radius < g.x0 || y - radius < g.y0 || x + radius > g.x0 + g.width_m() ||
      y + radius > g.y0 + g.height_m())
    return false;
  std::uint32_t i = 0, j = 0;
  if (!cell_of(g, x, y, i, j)) return false;
  // The point is within half a cell diagonal of its cell's centre, and a high cell's square within
  // half a diagonal of its own; the layer's distances are centre to centre.
  return clearance_[g.index(i, j)] > radius + g.resolution * M_SQRT2;
}

bool Terrain::high_within(double x, double y, double radius) const {
  if (clearance_.empty()) return false;
  const GridSpec& g = primary_grid();
  std::uint32_t i = 0, j = 0;
  if (!cell_of(g, x, y, i, j)) return false;
  // The point is within half a cell diagonal of its cell's centre, and the layer's distance is
  // from that centre to the nearest high cell's (a float: a hair of margin).
  return double(clearance_[g.index(i, j)]) + 0.5 * g.resolution * M_SQRT2 + 1e-6 < radius;
}

void Terrain::update_blocked_bits(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1,
                                  std::uint32_t j1) {
  for (std::uint32_t j = j0; j <= j1; ++j) {
    std::uint64_t* row = &blocked_bits_[std::size_t(j) * blocked_row_words_];
    for (std::uint32_t i = i0; i <= i1; ++i) {
      const std::uint64_t bit = 1ull << (i & 63);
      if (occupancy_free(occupancy_->at(i, j))) {
        row[i >> 6] &= ~bit;
      } else {
        row[i >> 6] |= bit;
      }
    }
  }
}

bool Terrain::any_blocked(std::uint32_t j, std::uint32_t i0, std::uint32_t i1) const {
  const std::uint64_t* row = &blocked_bits_[std::size_t(j) * blocked_row_words_];
  const std::uint32_t w0 = i0 >> 6, w1 = i1 >> 6;
  const std::uint64_t first = ~0ull << (i0 & 63), last = ~0ull >> (63 - (i1 & 63));
  if (w0 == w1) return (row[w0] & first & last) != 0;
  if (row[w0] & first) return true;
  for (std::uint32_t w = w0 + 1; w < w1; ++w) {
    if (row[w]) return true;
  }
  return (row[w1] & last) != 0;
}

bool Terrain::compute_standable(std::uint32_t i, std::uint32_t j) const {
  const GridSpec& g = primary_grid();
  return standable_at(g.cell_centre_x(i), g.cell_centre_y(j));
}

double Terrain::compute_obstacle_height(std::uint32_t i, std::uint32_t j) const {
  const GridSpec& g = primary_grid();
  const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
  std::uint32_t a = 0, b = 0;
  if (heights_ && cell_of(heights_->grid, x, y, a, b) && std::isfinite(heights_->at(a, b))) {
    return heights_->at(a, b);
  }
  if (occupancy_ && cell_of(occupancy_->grid, x, y, a, b)) {
    const std::int8_t v = occupancy_->at(a, b);
    if (occupancy_free(v)) return 0.0;
    if (v >= 50 && flat_obstacles_) return 0.0;
  }
  return kUnpassable;
}

}  // namespace stepmap::planner
