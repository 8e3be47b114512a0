#include "core/depth_rays.h"

#include <bit>
#include <cmath>

namespace stepmap {

namespace {

// Normalised distorted -> undistorted by fixed-point iteration (as OpenCV's undistortPoints).
void undistort(const Distortion& d, double xd, double yd, double& x, double& y) {
  x = xd;
  y = yd;
  for (int it = 0; it < 40; ++it) {
    const double r2 = x * x + y * y;
    const double dx = 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x);
    const double dy = d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
    const double radial = radial_factor(d, r2);
    const double nx = (xd - dx) / radial, ny = (yd - dy) / radial;
    const bool done = std::abs(nx - x) + std::abs(ny - y) < 1e-15;
    x = nx;
    y = ny;
    if (done) break;
  }
}

}  // namespace

std::vector<std::array<float, 4>> depth_ray_table(const CameraModel& c, DepthKind kind) {
  std::vector<std::array<float, 4>> table(std::size_t{c.width} * c.height, {0, 0, 0, 0});
  const double fold = fold_radius_sq(c.distortion);
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
      double x = 0, y = 0;
      undistort(c.distortion, xd, yd, x, y);
      // A pixel whose ray is beyond the distortion's fold, or where the iteration did not
      // converge, has no ray: w = 0 and the kernels drop it.
      double rx = 0, ry = 0;
      distort_normalized(c.distortion, x, y, rx, ry);
      if (!(x * x + y * y < fold) || !(std::hypot(rx - xd, ry - yd) < 1e-6)) continue;
      const double n = kind == DepthKind::kRadial ? std::sqrt(x * x + y * y + 1.0) : 1.0;
      table[std::size_t{v} * c.width + u] = {static_cast<float>(x / n), static_cast<float>(y / n),
                                             static_cast<float>(1.0 / n), 1.0f};
    }
  }
  return table;
}

std::uint32_t ordered_height(float h) {
  const std::uint32_t u = std::bit_cast<std::uint32_t>(h == 0.0f ? 0.0f : h);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

float height_from_ordered(std::uint32_t e) {
  const std::uint32_t u = (e & 0x80000000u) ? (e & 0x7FFFFFFFu) : ~e;
  return std::bit_cast<float>(u);
}

}  // namespace stepmap
