#include "planner/terrain_features.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace stepmap {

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
      if (o.max_over_cell) {
        // The straddling rim: a cell's projected width on the region's axes, |cos| + |sin| of
        // the axis against the grid, half of it in expectation over where the edge falls.
        const double rim = 0.5 * g.resolution * (std::abs(axis.x()) + std::abs(axis.y()));
        r.length = std::max(r.length - rim, g.resolution);
        r.width = std::max(r.width - rim, g.resolution);
      }
      r.orientation = std::atan2(axis.y(), axis.x());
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
