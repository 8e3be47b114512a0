#include "stepmap/apps/warp_demo_scene.h"

#include <cmath>
#include <cstdlib>

#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"

namespace stepmap::apps {

CameraModel warp_demo_camera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 480.0;
  c.fy = 480.0;
  c.cx = 322.5;
  c.cy = 236.0;
  c.distortion = {-0.30, 0.11, 0.0008, -0.0005, -0.018, 0, 0, 0};
  return c;
}

Pose warp_demo_pose(std::uint32_t frame, std::uint32_t frames) {
  const double s = frames > 1 ? static_cast<double>(frame) / (frames - 1) : 0.0;
  const Eigen::Vector2d start(-1.4, -1.3), goal(1.3, 1.2);
  const Eigen::Vector2d dir = (goal - start).normalized();
  const Eigen::Vector2d side(-dir.y(), dir.x());
  const double phase = s * 6.0 * M_PI;  // three strides
  const Eigen::Vector2d xy = start + s * (goal - start) + 0.03 * std::sin(phase) * side;
  const double z = 1.45 + 0.015 * std::cos(2.0 * phase);
  const Eigen::Vector2d look = xy + 1.3 * dir + 0.2 * std::sin(phase * 0.5) * side;
  return look_at(Eigen::Vector3d(xy.x(), xy.y(), z), Eigen::Vector3d(look.x(), look.y(), 0.0))
      .value();
}

WarpDemoScore score_warp_mosaic(const FloorMosaic& mosaic, const sim::FloorScene& scene) {
  WarpDemoScore s;
  const GridSpec& g = mosaic.grid;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t cell = g.index(i, j);
      if (mosaic.last_seen[cell] == kNeverSeen) continue;
      const double X = g.cell_centre_x(i), Y = g.cell_centre_y(j);
      if (sim::distance_to_colour_edge(scene, X, Y) < 0.02) continue;
      const sim::Rgb truth = sim::floor_colour(scene, X, Y);
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok &= std::abs(channel_of(mosaic.rgba[cell], c) - truth[c]) <= 12;
      ++s.compared;
      s.matching += ok ? 1 : 0;
    }
  }
  return s;
}

}  // namespace stepmap::apps
