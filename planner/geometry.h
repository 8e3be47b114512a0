#pragma once
// Exact coverage of floor cells by convex shapes (foot rectangles, swing hulls, segments), by the
// separating-axis test: a cell is covered when the shape and the cell's square overlap with
// positive area (touching edges do not count), or, for a segment, when they touch at all.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "stepmap/core/grid_spec.h"
#include "stepmap/planner/footstep.h"

namespace stepmap::planner {

struct Vec2 {
  double x = 0, y = 0;
};

// Corners of a foot's sole rectangle, counter-clockwise.
std::array<Vec2, 4> foot_corners(const FootPose& foot, double length, double width);
// The same with the heading's cosine and sine given (the planner keeps them per heading bin).
std::array<Vec2, 4> foot_corners(const FootPose& foot, double length, double width, double c,
                                 double s);

// Convex hull (counter-clockwise, no repeated points) of a point set.
std::vector<Vec2> convex_hull(std::vector<Vec2> points);
// The same without allocating: sorts `points` in place and writes the hull into `scratch` (at
// least twice as many elements as points), returning the hull's part of it.
std::span<const Vec2> convex_hull(std::span<Vec2> points, std::span<Vec2> scratch);

// Whether two convex polygons overlap with positive area (strict) or touch at all (!strict).
bool polygons_overlap(std::span<const Vec2> a, std::span<const Vec2> b, bool strict = true);

// The x-interval where the horizontal line at y meets a convex polygon; false when it misses.
bool line_span(std::span<const Vec2> polygon, double y, double& lo, double& hi);

// A convex polygon (at most 8 vertices: soles, swing hulls, segments) prepared for many
// overlap tests against axis-aligned boxes: its edge normals and its own projections on them
// are computed once, so each box costs an AABB comparison and one projection per edge.
class ConvexShape {
 public:
  explicit ConvexShape(std::span<const Vec2> polygon);
  // Positive-area overlap for polygons, touching for segments.
  bool overlaps_box(double x0, double y0, double x1, double y1) const;

 private:
  static constexpr std::size_t kMax = 8;
  std::size_t n_ = 0;
  std::size_t axes_ = 0;
  std::array<Vec2, kMax> axis_{};
  std::array<double, kMax> lo_{}, hi_{}, tol_{};
  double xmin_ = 0, xmax_ = 0, ymin_ = 0, ymax_ = 0;
};

// A non-empty polygon's bounding box and the grid rows it spans (clamped to the grid; j0 > j1
// when it misses every row), for the coverage walks below.
struct PolygonRows {
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  long j0 = 0, j1 = -1;
};
inline PolygonRows polygon_rows(const GridSpec& grid, std::span<const Vec2> polygon) {
  PolygonRows b{polygon[0].x, polygon[0].x, polygon[0].y, polygon[0].y};
  for (const Vec2& v : polygon) {
    b.ylo = std::min(b.ylo, v.y);
    b.yhi = std::max(b.yhi, v.y);
    b.xlo = std::min(b.xlo, v.x);
    b.xhi = std::max(b.xhi, v.x);
  }
  const double r = grid.resolution;
  b.j0 = std::max<long>(0, static_cast<long>(std::floor((b.ylo - grid.y0) / r)));
  b.j1 =
      std::min<long>(long(grid.height) - 1, static_cast<long>(std::floor((b.yhi - grid.y0) / r)));
  return b;
}

// Calls visit(j, i0, i1) for every row j of `grid` that a convex polygon (three vertices or more)
// overlaps with positive area, with the row's covered cells i0 .. i1: a cell spans its row's
// whole height, so it meets the polygon's part in that row exactly where their x-ranges overlap,
// and the row's cells come from the polygon's x-extent within the row (the line spans at the
// row's two edges and the vertices between), with no per-cell test and a 1e-12 tolerance (as
// ConvexShape: touching is not overlapping). A row's top edge is the next row's bottom edge, so
// each line span is computed once. Returns false as soon as visit returns false.
template <class VisitRow>
bool for_each_covered_row(const GridSpec& grid, std::span<const Vec2> polygon, VisitRow&& visit) {
  if (polygon.size() < 3) return true;
  const PolygonRows rows = polygon_rows(grid, polygon);
  const double xlo = rows.xlo, xhi = rows.xhi, ylo = rows.ylo, yhi = rows.yhi;
  const double r = grid.resolution;
  const long j0 = rows.j0, j1 = rows.j1;
  constexpr double kEps = 1e-12;
  struct Span {
    bool hit = false;
    double lo = 0, hi = 0;
  };
  auto span_at = [&](double y) {
    Span out;
    out.hit = line_span(polygon, y, out.lo, out.hi);
    return out;
  };
  // Each row boundary's y from its own index, so that the row above meets the same line: a row
  // hands the span at its top edge to the next as that row's bottom.
  Span bottom_edge = span_at(grid.y0 + double(j0) * r);
  for (long j = j0; j <= j1; ++j) {
    const double y0 = grid.y0 + double(j) * r, y1 = grid.y0 + double(j + 1) * r;
    const Span top = span_at(y1);
    const Span bottom = std::exchange(bottom_edge, top);
    if (yhi <= y0 + kEps || ylo >= y1 - kEps) continue;  // the row is only touched
    // The polygon's x-extent within the row.
    double ext_lo = xhi, ext_hi = xlo;
    if (bottom.hit) ext_lo = std::min(ext_lo, bottom.lo), ext_hi = std::max(ext_hi, bottom.hi);
    if (top.hit) ext_lo = std::min(ext_lo, top.lo), ext_hi = std::max(ext_hi, top.hi);
    for (const Vec2& v : polygon) {
      if (v.y >= y0 && v.y <= y1) ext_lo = std::min(ext_lo, v.x), ext_hi = std::max(ext_hi, v.x);
    }
    if (ext_lo > ext_hi) continue;
    long i0 = std::max<long>(0, static_cast<long>(std::floor((ext_lo - grid.x0) / r)));
    long i1 =
        std::min<long>(long(grid.width) - 1, static_cast<long>(std::floor((ext_hi - grid.x0) / r)));
    // Overlap with positive area: a cell that the extent only touches at an end is not covered.
    auto covered = [&](long i) {
      const double x0 = grid.x0 + i * r;
      return x0 < ext_hi - kEps && x0 + r > ext_lo + kEps;
    };
    while (i0 <= i1 && !covered(i0)) ++i0;
    while (i1 >= i0 && !covered(i1)) --i1;
    if (i0 > i1) continue;
    if (!visit(static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(i0),
               static_cast<std::uint32_t>(i1)))
      return false;
  }
  return true;
}

// Calls visit(i, j) for every cell of `grid` a convex polygon overlaps with positive area (two
// vertices: a segment, every cell it touches), row by row: the rows of for_each_covered_row. A
// segment's cells get the separating-axis test (ConvexShape), with the same 1e-12 tolerance.
// Returns false as soon as visit returns false.
template <class Visit>
bool for_each_covered_cell(const GridSpec& grid, std::span<const Vec2> polygon, Visit&& visit) {
  if (polygon.empty()) return true;
  if (polygon.size() >= 3) {
    return for_each_covered_row(grid, polygon,
                                [&](std::uint32_t j, std::uint32_t i0, std::uint32_t i1) {
                                  for (std::uint32_t i = i0; i <= i1; ++i) {
                                    if (!visit(i, j)) return false;
                                  }
                                  return true;
                                });
  }
  const PolygonRows rows = polygon_rows(grid, polygon);
  const double xlo = rows.xlo, xhi = rows.xhi;
  const double r = grid.resolution;
  const long j0 = rows.j0, j1 = rows.j1;
  const ConvexShape segment(polygon);
  for (long j = j0; j <= j1; ++j) {
    const double y0 = grid.y0 + j * r, y1 = y0 + r;
    // The segment's x-extent within the row.
    double ext_lo = xhi, ext_hi = xlo;
    double a = 0, b = 0;
    if (line_span(polygon, y0, a, b)) ext_lo = std::min(ext_lo, a), ext_hi = std::max(ext_hi, b);
    if (line_span(polygon, y1, a, b)) ext_lo = std::min(ext_lo, a), ext_hi = std::max(ext_hi, b);
    for (const Vec2& v : polygon) {
      if (v.y >= y0 && v.y <= y1) ext_lo = std::min(ext_lo, v.x), ext_hi = std::max(ext_hi, v.x);
    }
    if (ext_lo > ext_hi) continue;
    const long i0 = std::max<long>(0, static_cast<long>(std::floor((ext_lo - grid.x0) / r)));
    const long i1 =
        std::min<long>(long(grid.width) - 1, static_cast<long>(std::floor((ext_hi - grid.x0) / r)));
    for (long i = i0; i <= i1; ++i) {
      const double x0 = grid.x0 + i * r;
      if (segment.overlaps_box(x0, y0, x0 + r, y1) &&
          !visit(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)))
        return false;
    }
  }
  return true;
}

}  // namespace stepmap::planner
