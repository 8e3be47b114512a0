#include "stepmap/sim/floor_scene.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "stepmap/sim/parallel.h"

namespace stepmap::sim {

FloorScene lab_floor_scene() {
  FloorScene s;
  s.patches = {
      {0.9, 0.3, 0.6, 0.4, 0.35, {210, 40, 40}},     // red
      {-0.6, 1.1, 0.5, 0.5, -0.2, {40, 170, 60}},    // green
      {0.2, -1.0, 0.8, 0.3, 1.1, {40, 70, 200}},     // blue
      {-1.2, -0.5, 0.35, 0.6, 0.0, {230, 200, 40}},  // yellow
      {1.5, 1.4, 0.4, 0.4, 0.785, {230, 120, 30}},   // orange
  };
  return s;
}

namespace {

// Point in a patch's own frame.
void to_patch(const FloorPatch& p, double X, double Y, double& a, double& b) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double dx = X - p.cx, dy = Y - p.cy;
  a = c * dx + s * dy;
  b = -s * dx + c * dy;
}

}  // namespace

Rgb floor_colour(const FloorScene& scene, double X, double Y) {
  for (auto it = scene.patches.rbegin(); it != scene.patches.rend(); ++it) {
    double a = 0, b = 0;
    to_patch(*it, X, Y, a, b);
    if (std::abs(a) <= 0.5 * it->length && std::abs(b) <= 0.5 * it->width) return it->colour;
  }
  const long ix = static_cast<long>(std::floor(X / scene.tile));
  const long iy = static_cast<long>(std::floor(Y / scene.tile));
  return ((ix + iy) & 1) ? scene.tile_b : scene.tile_a;
}

double distance_to_colour_edge(const FloorScene& scene, double X, double Y) {
  auto frac_dist = [&](double v) {
    const double r = v / scene.tile - std::floor(v / scene.tile);
    return std::min(r, 1.0 - r) * scene.tile;
  };
  double d = std::min(frac_dist(X), frac_dist(Y));
  for (const FloorPatch& p : scene.patches) {
    double a = 0, b = 0;
    to_patch(p, X, Y, a, b);
    const double ea = std::abs(a) - 0.5 * p.length;  // signed distance to the outline, per axis
    const double eb = std::abs(b) - 0.5 * p.width;
    const double outside = std::hypot(std::max(ea, 0.0), std::max(eb, 0.0));
    const double inside = std::min(std::max(ea, eb), 0.0);
    d = std::min(d, std::abs(outside + inside));
  }
  return d;
}

ImageRGB8 render_floor_view(const FloorScene& scene, const CameraModel& camera,
                            const Pose& T_world_cam, int supersample) {
  ImageRGB8 image(camera.width, camera.height);
  const Eigen::Matrix3d R = T_world_cam.linear();
  const Eigen::Vector3d centre = T_world_cam.translation();
  const int n = std::max(1, supersample);
  auto render_rows = [&](std::uint32_t v_begin, std::uint32_t v_end) {
    for (std::uint32_t v = v_begin; v < v_end; ++v) {
      for (std::uint32_t u = 0; u < camera.width; ++u) {
        double acc[3] = {0, 0, 0};
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const double pu = u + (sx + 0.5) / n - 0.5;
            const double pv = v + (sy + 0.5) / n - 0.5;
            double x = 0, y = 0;
            undistort_normalized(camera.distortion, (pu - camera.cx) / camera.fx,
                                 (pv - camera.cy) / camera.fy, x, y);
            const Eigen::Vector3d ray = R * Eigen::Vector3d(x, y, 1.0);
            Rgb colour = scene.sky;
            if (ray.z() < -1e-9 && centre.z() > 0.0) {
              const double t = -centre.z() / ray.z();
              colour = floor_colour(scene, centre.x() + t * ray.x(), centre.y() + t * ray.y());
            }
            for (int c = 0; c < 3; ++c) acc[c] += colour[c];
          }
        }
        std::uint8_t* px = image.at(u, v);
        for (int c = 0; c < 3; ++c)
          px[c] = static_cast<std::uint8_t>(std::lround(acc[c] / (n * n)));
      }
    }
  };
  // Pixels are independent, so rows on all cores give the same image as one thread.
  parallel_for(camera.height, 8, [&](std::size_t begin, std::size_t end) {
    render_rows(static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(end));
  });
  return image;
}

}  // namespace stepmap::sim
