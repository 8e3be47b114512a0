#include "stepmap/planner/terrain_features.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace stepmap {

namespace {

// The central second moments (per unit area) of a rectangle L x W at `angle`, grown by the
// axis-aligned square of side `cell` (their Minkowski sum: the set of cell centres whose cell
// meets the rectangle). The sum is the convex hull of the pairwise vertex sums; its moments
// come from the polygon formulas.
Eigen::Matrix2d grown_rectangle_moments(double length, double width, double angle, double cell) {
  const double c = std::cos(angle), s = std::sin(angle);
  std::array<Eigen::Vector2d, 16> points;
  std::size_t n = 0;
  for (const double a : {-0.5, 0.5}) {
    for (const double b : {-0.5, 0.5}) {
      const Eigen::Vector2d corner(a * length * c - b * width * s, a * length * s + b * width * c);
      for (const double dx : {-0.5, 0.5}) {
        for (const double dy : {-0.5, 0.5}) points[n++] = corner + Eigen::Vector2d(dx, dy) * cell;
      }
    }
  }
  // Monotone chain hull, counter-clockwise.
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::array<Eigen::Vector2d, 32> hull;
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  --k;  // the last point repeats the first
  double area = 0, xx = 0, yy = 0, xy = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d& q = hull[(i + 1) % k];
    const double w = p.x() * q.y() - q.x() * p.y();
    area += w / 2;
    xx += w * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) / 12;
    yy += w * (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) / 12;
    xy += w * (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y()) / 24;
  }
  Eigen::Matrix2d m;
  m << xx / area, xy / area, xy / area, yy / area;  // centred: the hull is point-symmetric
  return m;
}

// Gauss-Newton on (length, width, angle) until the grown rectangle's moments are `target`,
// starting from the given values (the ungrown estimate, close). Returns false, leaving the
// values, when it does not converge.
bool fit_grown_rectangle(const Eigen::Matrix2d& target, double cell, double& length, double& width,
                         double& angle) {
  Eigen::Vector3d p(length, width, angle);
  auto residual = [&](const Eigen::Vector3d& q) {
    const Eigen::Matrix2d m = grown_rectangle_moments(q(0), q(1), q(2), cell) - target;
    return Eigen::Vector3d(m(0, 0), m(0, 1), m(1, 1));
  };
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector3d r0 = residual(p);
    Eigen::Matrix3d jacobian;
    for (int d = 0; d < 3; ++d) {
      Eigen::Vector3d q = p;
      const double h = d == 2 ? 1e-6 : 1e-6 * std::max(p(d), cell);
      q(d) += h;
      jacobian.col(d) = (residual(q) - r0) / h;
    }
    const Eigen::Vector3d step = jacobian.fullPivLu().solve(-r0);
    if (!step.allFinite()) return false;
    p += step;
    p(0) = std::max(p(0), 0.1 * cell);
    p(1) = std::max(p(1), 0.1 * cell);
    if (std::abs(step(0)) < 1e-7 && std::abs(step(1)) < 1e-7 && std::abs(step(2)) < 1e-7) {
      length = p(0);
      width = p(1);
      angle = p(2);
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<FlatRegion> flat_regions(const HeightMap& map, const TerrainFeatureOptions& o) {
  const GridSpec& g = map.grid;
  std::vector<int> label(g.cell_count(), -1);
  std::vector<FlatRegion> regions;
  std::vector<std::uint32_t> stack;
  const double cell_area = g.resolution * g.resolution;
  for (std::uint32_t j0 = 0; j0 < g.height; ++j0) {
    for (std::uint32_t i0 = 0; i0 < g.width; ++i0) {
      const std::size_t seed = g.index(i0, j0);
      const float h0 = map.height[seed];
      if (label[seed] >= 0 || !std::isfinite(h0) || h0 <= o.floor_height) continue;
      // Flood fill over 4-neighbours whose height is within the step tolerance.
      const int id = static_cast<int>(regions.size());
      double sum_h = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      std::size_t n = 0;
      stack.assign(1, static_cast<std::uint32_t>(seed));
      label[seed] = id;
      while (!stack.empty()) {
        const std::uint32_t c = stack.back();
        stack.pop_back();
        const std::uint32_t i = c % g.width, j = c / g.width;
        const double x = g.cell_centre_x(i), y = g.cell_centre_y(j), h = map.height[c];
        sum_h += h;
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
        ++n;
        const std::int64_t neighbours[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& d : neighbours) {
          const std::int64_t ni = static_cast<std::int64_t>(i) + d[0],
                             nj = static_cast<std::int64_t>(j) + d[1];
          if (ni < 0 || nj < 0 || ni >= g.width || nj >= g.height) continue;
          const std::size_t nc =
              g.index(static_cast<std::uint32_t>(ni), static_cast<std::uint32_t>(nj));
          const float nh = map.height[nc];
          if (label[nc] >= 0 || !std::isfinite(nh) || nh <= o.floor_height ||
              std::abs(nh - h) > o.neighbour_step)
            continue;
          label[nc] = id;
          stack.push_back(static_cast<std::uint32_t>(nc));
        }
      }
      FlatRegion r;
      r.cells = n;
      r.area = n * cell_area;
      r.height = sum_h / n;
      r.cx = sx / n;
      r.cy = sy / n;
      // Axes from the second moments; a uniform rectangle of side L has variance L^2 / 12.
      Eigen::Matrix2d cov;
      cov << sxx / n - r.cx * r.cx, sxy / n - r.cx * r.cy, sxy / n - r.cx * r.cy,
          syy / n - r.cy * r.cy;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const double major = std::max(eig.eigenvalues()(1), 0.0),
                   minor = std::max(eig.eigenvalues()(0), 0.0);
      r.length =
          std::sqrt(12.0 * major + cell_area);  // + the cell's own extent (res^2 / 12 per axis)
      r.width = std::sqrt(12.0 * minor + cell_area);
      const Eigen::Vector2d axis = eig.eigenvectors().col(1);
      r.orientation = std::atan2(axis.y(), axis.x());
      if (o.cell_coverage > 0) {
        // Cell centres sample the top grown by the covered square (the straddling rim): fit the
        // rectangle whose grown outline has the region's second moments (the sampled moments
        // plus the cell's own res^2 / 12, as above).
        const double grow = o.cell_coverage * g.resolution;
        const Eigen::Matrix2d grown = cov + Eigen::Matrix2d::Identity() * (cell_area / 12.0);
        if (!fit_grown_rectangle(grown, grow, r.length, r.width, r.orientation)) {
          // A top too small or too square for the fit: the first-order rim, half the grown
          // square's width projected on the axes.
          const double rim = 0.5 * grow * (std::abs(axis.x()) + std::abs(axis.y()));
          r.length -= rim;
          r.width -= rim;
        } else {
          // An edge along the cell rows meets every straddling cell at the same phase, so the
          // raster cannot say where in its row the edge lies: take the middle, half the growth.
          // An edge that crosses a row's width or more over its length samples every phase, and
          // the grown model holds; in between, in proportion.
          const double off_rows = std::abs(std::remainder(r.orientation, std::numbers::pi / 2));
          const double phases_length = std::min(1.0, r.width * std::sin(off_rows) / grow);
          const double phases_width = std::min(1.0, r.length * std::sin(off_rows) / grow);
          r.length += 0.5 * grow * (1 - phases_length);
          r.width += 0.5 * grow * (1 - phases_width);
        }
        r.length = std::max(r.length, g.resolution);
        r.width = std::max(r.width, g.resolution);
      }
      if (r.orientation <= -std::numbers::pi / 2) r.orientation += std::numbers::pi;
      if (r.orientation > std::numbers::pi / 2) r.orientation -= std::numbers::pi;
      regions.push_back(r);
    }
  }
  std::vector<FlatRegion> kept;
  for (const FlatRegion& r : regions) {
    if (r.area >= o.min_area) kept.push_back(r);
  }
  std::sort(kept.begin(), kept.end(),
            [](const FlatRegion& a, const FlatRegion& b) { return a.area > b.area; });
  return kept;
}

std::vector<StairStep> stair_steps(const std::vector<FlatRegion>& regions, double x, double y,
                                   double heading, double corridor) {
  const double ux = std::cos(heading), uy = std::sin(heading);
  struct Candidate {
    double along;
    const FlatRegion* region;
  };
  std::vector<Candidate> ahead;
  for (const FlatRegion& r : regions) {
    const double dx = r.cx - x, dy = r.cy - y;
    const double along = dx * ux + dy * uy, across = -dx * uy + dy * ux;
    if (along > 0 && std::abs(across) <= corridor) ahead.push_back({along, &r});
  }
  std::sort(ahead.begin(), ahead.end(),
            [](const Candidate& a, const Candidate& b) { return a.along < b.along; });
  std::vector<StairStep> steps;
  double previous = 0;
  for (const Candidate& c : ahead) {
    const FlatRegion& r = *c.region;
    if (r.height <= previous) break;  // the staircase ends where the next region is not higher
    // Extents along and across the heading from the region's own axes.
    const double a = r.orientation - heading;
    const double along_extent = std::abs(std::cos(a)) > std::abs(std::sin(a)) ? r.length : r.width;
    const double across_extent = along_extent == r.length ? r.width : r.length;
    steps.push_back({r.height - previous, r.height, along_extent, across_extent});
    previous = r.height;
  }
  return steps;
}

}  // namespace stepmap
