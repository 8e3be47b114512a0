#include "stepmap/reference/warp_ground.h"

#include <algorithm>
#include <cmath>

#include "stepmap/core/frame_checks.h"

namespace stepmap::reference {

FloorProjection project_floor_point(const CameraModel& camera, const Pose& T_world_cam, double X,
                                    double Y, double fold_r2) {
  FloorProjection out;
  const Eigen::Vector3d p_cam = T_world_cam.inverse() * Eigen::Vector3d(X, Y, 0.0);
  out.z_cam = p_cam.z();
  if (!(p_cam.z() > 0.0)) {
    out.outcome = ProjectionOutcome::BehindCamera;
    return out;
  }
  const double x = p_cam.x() / p_cam.z();
  const double y = p_cam.y() / p_cam.z();
  out.r2 = x * x + y * y;
  double xd = 0, yd = 0;
  distort_normalized(camera.distortion, x, y, xd, yd);
  out.u = camera.fx * xd + camera.cx;
  out.v = camera.fy * yd + camera.cy;
  if (!(out.r2 < fold_r2)) {
    out.outcome = ProjectionOutcome::BeyondFold;
    return out;
  }
  const bool inside =
      out.u >= 0.0 && out.v >= 0.0 && out.u <= camera.width - 1.0 && out.v <= camera.height - 1.0;
  out.outcome = inside ? ProjectionOutcome::InImage : ProjectionOutcome::OutsideImage;
  return out;
}

double sample_bilinear(const ImageRGB8View& image, double u, double v, int c) {
  const std::uint32_t x0 = std::min(static_cast<std::uint32_t>(u), image.width - 1);
  const std::uint32_t y0 = std::min(static_cast<std::uint32_t>(v), image.height - 1);
  const std::uint32_t x1 = std::min(x0 + 1, image.width - 1);
  const std::uint32_t y1 = std::min(y0 + 1, image.height - 1);
  const double fx = u - x0;
  const double fy = v - y0;
  auto px = [&](std::uint32_t x, std::uint32_t y) {
    return static_cast<double>(image.pixels[(std::size_t{y} * image.width + x) * 3 + c]);
  };
  const double top = px(x0, y0) * (1.0 - fx) + px(x1, y0) * fx;
  const double bottom = px(x0, y1) * (1.0 - fx) + px(x1, y1) * fx;
  return top * (1.0 - fy) + bottom * fy;
}

Status warp_ground(const ImageRGB8View& image, const CameraModel& camera, const Pose& T_world_cam,
                   std::uint32_t frame_index, FloorMosaic& mosaic,
                   std::span<const BodyBox> occluders, double margin) {
  const GridSpec& grid = mosaic.grid;
  STEPMAP_TRY(check_floor_camera_frame(camera, image, T_world_cam, grid));
  if (mosaic.rgba.size() != grid.cell_count() || mosaic.last_seen.size() != grid.cell_count()) {
    return make_error("mosaic layers do not match its grid " + to_string(grid));
  }
  const double fold_r2 = fold_radius_sq(camera.distortion);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const FloorProjection proj = project_floor_point(camera, T_world_cam, grid.cell_centre_x(i),
                                                       grid.cell_centre_y(j), fold_r2);
      if (proj.outcome != ProjectionOutcome::InImage) continue;
      if (!occluders.empty() &&
          stepmap::line_of_sight_blocked(T_world_cam.translation(), grid.cell_centre_x(i),
                                         grid.cell_centre_y(j), occluders, margin)) {
        continue;
      }
      std::uint32_t rgb[3];
      for (int c = 0; c < 3; ++c) {
        const double value = sample_bilinear(image, proj.u, proj.v, c);
        rgb[c] = static_cast<std::uint32_t>(std::clamp(std::floor(value + 0.5), 0.0, 255.0));
      }
      const std::size_t cell = grid.index(i, j);
      mosaic.rgba[cell] = pack_rgba(rgb[0], rgb[1], rgb[2]);
      mosaic.last_seen[cell] = frame_index;
    }
  }
  return ok_status();
}

}  // namespace stepmap::reference
