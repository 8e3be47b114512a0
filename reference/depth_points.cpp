#include "stepmap/reference/depth_points.h"

#include <cmath>
#include <limits>

#include "stepmap/core/depth_rays.h"

namespace stepmap::reference {

std::vector<std::uint8_t> flying_pixels(std::span<const float> depth,
                                        std::span<const float> offsets, std::uint32_t width,
                                        float jump) {
  std::vector<std::uint8_t> out(depth.size(), 0);
  if (width == 0 || jump <= 0) return out;
  const auto corrected = [&](std::size_t i) {
    return offsets.empty() ? depth[i] : depth[i] - offsets[i];
  };
  const std::size_t w = width, h = depth.size() / width;
  const auto between = [&](float d, float a, float b, float limit) {
    return std::abs(d - a) > limit && std::abs(d - b) > limit && (d - a) * (d - b) < 0.0f;
  };
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      const float d = corrected(i);
      const float limit = jump * d;
      bool f = false;
      if (x > 0 && x + 1 < w) f = f || between(d, corrected(i - 1), corrected(i + 1), limit);
      if (y > 0 && y + 1 < h) f = f || between(d, corrected(i - w), corrected(i + w), limit);
      out[i] = f ? 1 : 0;
    }
  }
  return out;
}

std::vector<double> surface_normal_z(std::span<const float> depth,
                                     std::span<const std::array<float, 4>> rays,
                                     std::span<const float> offsets, const Pose& T_world_cam,
                                     float near, float far, std::uint32_t width) {
  std::vector<double> out(depth.size(), std::nan(""));
  if (width == 0) return out;
  const std::size_t w = width, h = depth.size() / width;
  const auto corrected = [&](std::size_t i) {
    return offsets.empty() ? depth[i] : depth[i] - offsets[i];
  };
  const auto usable = [&](std::size_t i) {
    const float d = corrected(i);
    return d > 0.0f && d >= near && d <= far && !std::isinf(d) && rays[i][3] != 0.0f;
  };
  const auto point = [&](std::size_t i) {
    const double d = corrected(i);
    return Eigen::Vector3d(d * rays[i][0], d * rays[i][1], d * rays[i][2]);
  };
  // Toward the neighbour with the smaller range step (the first one on a tie), as the shader.
  const auto tangent = [&](std::size_t i, bool has_a, std::size_t a, bool has_b,
                           std::size_t b) -> Eigen::Vector3d {
    has_a = has_a && usable(a);
    has_b = has_b && usable(b);
    const float d = corrected(i);
    if (has_a && (!has_b || std::abs(corrected(a) - d) <= std::abs(corrected(b) - d))) {
      return point(a) - point(i);
    }
    if (has_b) return point(b) - point(i);
    return Eigen::Vector3d::Zero();
  };
  const Eigen::Matrix3d R = T_world_cam.linear();
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      if (!usable(i)) continue;
      const Eigen::Vector3d tx = tangent(i, x > 0, i - 1, x + 1 < w, i + 1);
      const Eigen::Vector3d ty = tangent(i, y > 0, i - w, y + 1 < h, i + w);
      const Eigen::Vector3d n = R * tx.cross(ty);
      if (n.squaredNorm() == 0.0) continue;
      out[i] = std::abs(n.z()) / n.norm();
    }
  }
  return out;
}

double depth_inside_body(const Eigen::Vector3d& p, std::span<const BodyBox> body, double margin) {
  double best = -std::numeric_limits<double>::infinity();
  for (const BodyBox& b : body) {
    const Eigen::Vector3d local = b.T_world_box.inverse() * p;
    const Eigen::Vector3d half = b.size / 2 + Eigen::Vector3d::Constant(margin);
    best = std::max(best, (half - local.cwiseAbs()).minCoeff());
  }
  return best;
}

void depth_points(std::span<const float> depth, std::span<const std::array<float, 4>> rays,
                  std::span<const float> offsets, const Pose& T_world_cam, float near, float far,
                  std::vector<Point4>& points, const PointFilters& filters, std::uint32_t width,
                  std::span<const BodyBox> body) {
  points.assign(depth.size(), Point4{0, 0, 0, 0});
  const std::vector<std::uint8_t> flying =
      flying_pixels(depth, offsets, width, filters.flying_jump);
  std::vector<double> normal_z;
  if (filters.steep_cos > 0) {
    normal_z = surface_normal_z(depth, rays, offsets, T_world_cam, near, far, width);
  }
  for (std::size_t i = 0; i < depth.size(); ++i) {
    float d = depth[i];
    if (!offsets.empty()) d -= offsets[i];
    if (!(d > 0.0f && d >= near && d <= far && !std::isinf(d)) || rays[i][3] == 0.0f) continue;
    if (flying[i]) continue;
    // NaN (slope unknown) fails the comparison: the point is kept.
    if (!normal_z.empty() && normal_z[i] < filters.steep_cos) continue;
    const Eigen::Vector3d c =
        static_cast<double>(d) * Eigen::Vector3d(rays[i][0], rays[i][1], rays[i][2]);
    const Eigen::Vector3d w = T_world_cam * c;
    if (!body.empty() && depth_inside_body(w, body, filters.body_margin) > 0) continue;
    points[i] = {static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()),
                 1.0f};
  }
}

}  // namespace stepmap::reference
