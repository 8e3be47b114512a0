#include "stepmap/planner/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stepmap::planner {

std::array<Vec2, 4> foot_corners(const FootPose& f, double length, double width) {
  return foot_corners(f, length, width, std::cos(f.theta), std::sin(f.theta));
}

std::array<Vec2, 4> foot_corners(const FootPose& f, double length, double width, double c,
                                 double s) {
  const double hl = length / 2, hw = width / 2;
  auto at = [&](double a, double b) {
    return Vec2{f.x + c * a - s * b, f.y + s * a + c * b};
  };
  return {at(hl, hw), at(-hl, hw), at(-hl, -hw), at(hl, -hw)};
}

std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::vector<Vec2> scratch(2 * p.size());
  const std::span<const Vec2> h = convex_hull(std::span(p), std::span(scratch));
  return {h.begin(), h.end()};
}

std::span<const Vec2> convex_hull(std::span<Vec2> p, std::span<Vec2> h) {
  std::sort(p.begin(), p.end(),
            [](const Vec2& a, const Vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3) return p;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  return h.first(k - 1);
}

namespace {

// Projections of a polygon onto an axis.
void project(std::span<const Vec2> poly, double ax, double ay, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const Vec2& v : poly) {
    const double d = v.x * ax + v.y * ay;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
}

}  // namespace

// Separating-axis test over the edge normals of both polygons. `strict`: overlap must have
// positive length on every axis (area overlap); otherwise touching counts (for segments).
bool polygons_overlap(std::span<const Vec2> a, std::span<const Vec2> b, bool strict) {
  constexpr double kEps = 1e-12;
  for (std::span<const Vec2> poly : {a, b}) {
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& p = poly[i];
      const Vec2& q = poly[(i + 1) % n];
      const double ax = -(q.y - p.y), ay = q.x - p.x;
      if (ax == 0 && ay == 0) continue;
      double alo, ahi, blo, bhi;
      project(a, ax, ay, alo, ahi);
      project(b, ax, ay, blo, bhi);
      const double scale = (std::abs(ax) + std::abs(ay)) * kEps;
      if (strict ? (ahi <= blo + scale || bhi <= alo + scale)
                 : (ahi < blo - scale || bhi < alo - scale)) {
        return false;
      }
    }
  }
  return true;
}

ConvexShape::ConvexShape(std::span<const Vec2> poly) {
  n_ = std::min(poly.size(), kMax);
  xmin_ = ymin_ = std::numeric_limits<double>::infinity();
  xmax_ = ymax_ = -xmin_;
  for (std::size_t i = 0; i < n_; ++i) {
    xmin_ = std::min(xmin_, poly[i].x);
    xmax_ = std::max(xmax_, poly[i].x);
    ymin_ = std::min(ymin_, poly[i].y);
    ymax_ = std::max(ymax_, poly[i].y);
  }
  const std::size_t edges = n_ < 3 ? std::min<std::size_t>(n_, 1) : n_;
  std::size_t k = 0;
  for (std::size_t i = 0; i < edges; ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % n_];
    const Vec2 a{-(q.y - p.y), q.x - p.x};
    if (a.x == 0 && a.y == 0) continue;
    axis_[k] = a;
    project(poly.first(n_), a.x, a.y, lo_[k], hi_[k]);
    tol_[k] = (std::abs(a.x) + std::abs(a.y)) * 1e-12;
    ++k;
  }
  for (std::size_t i = k; i < kMax; ++i) axis_[i] = {0, 0};
  axes_ = k;
}

bool ConvexShape::overlaps_box(double x0, double y0, double x1, double y1) const {
  constexpr double kEps = 1e-12;
  const bool strict = n_ >= 3;
  if (strict
          ? (xmax_ <= x0 + kEps || xmin_ >= x1 - kEps || ymax_ <= y0 + kEps || ymin_ >= y1 - kEps)
          : (xmax_ < x0 - kEps || xmin_ > x1 + kEps || ymax_ < y0 - kEps || ymin_ > y1 + kEps)) {
    return false;
  }
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1), hx = 0.5 * (x1 - x0),
               hy = 0.5 * (y1 - y0);
  for (std::size_t k = 0; k < axes_; ++k) {
    const double c = axis_[k].x * cx + axis_[k].y * cy;
    const double r = hx * std::abs(axis_[k].x) + hy * std::abs(axis_[k].y);
    if (strict ? (hi_[k] <= c - r + tol_[k] || c + r <= lo_[k] + tol_[k])
               : (hi_[k] < c - r - tol_[k] || c + r < lo_[k] - tol_[k])) {
      return false;
    }
  }
  return true;
}

bool line_span(std::span<const Vec2> polygon, double y, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % n];
    if ((p.y <= y && q.y >= y) || (q.y <= y && p.y >= y)) {
      if (p.y == q.y) {
        lo = std::min({lo, p.x, q.x});
        hi = std::max({hi, p.x, q.x});
      } else {
        const double x = p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x);
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    if (n == 1) break;
  }
  return lo <= hi;
}

}  // namespace stepmap::planner
