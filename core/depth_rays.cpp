#include "stepmap/core/depth_rays.h"

#include <bit>
#include <cmath>

namespace stepmap {

std::vector<std::array<float, 4>> depth_ray_table(const CameraModel& c, DepthKind kind) {
  std::vector<std::array<float, 4>> table(std::size_t{c.width} * c.height, {0, 0, 0, 0});
  const double fold = fold_radius_sq(c.distortion);
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
      double x = 0, y = 0;
      undistort_normalized(c.distortion, xd, yd, x, y, 40);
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
