#include "stepmap/calib/tof_offsets.h"

#include <cmath>
#include <limits>

#include "stepmap/core/depth_rays.h"

namespace stepmap::calib {

Result<std::vector<float>> estimate_tof_offsets(const std::vector<DepthImage>& frames,
                                                const CameraModel& camera,
                                                const Eigen::Vector3d& wall_normal,
                                                double wall_distance,
                                                const TofOffsetOptions& options) {
  STEPMAP_TRY(validate(camera));
  if (frames.size() < options.min_frames) {
    return make_error("ToF offsets: " + std::to_string(frames.size()) + " wall frames; at least " +
                      std::to_string(options.min_frames) + " are needed");
  }
  if (!(wall_normal.norm() > 0.5) || !(wall_distance > 0) || !std::isfinite(wall_distance)) {
    return make_error("ToF offsets: the wall needs a unit normal and a positive distance");
  }
  const Eigen::Vector3d n = wall_normal.normalized();
  const std::size_t pixels = std::size_t{camera.width} * camera.height;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].width != camera.width || frames[f].height != camera.height) {
      return make_error("ToF offsets: frame " + std::to_string(f) + " is " +
                        std::to_string(frames[f].width) + "x" + std::to_string(frames[f].height) +
                        ", the camera " + std::to_string(camera.width) + "x" +
                        std::to_string(camera.height));
    }
  }
  const auto rays = depth_ray_table(camera, DepthKind::kRadial);
  std::vector<float> offsets(pixels, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < pixels; ++i) {
    const Eigen::Vector3d u(rays[i][0], rays[i][1], rays[i][2]);
    const double along = n.dot(u);
    if (rays[i][3] == 0.0f || !(along > 1e-3)) continue;
    const double expected = wall_distance / along;  // radial range to the plane
    double sum = 0;
    std::size_t count = 0;
    for (const DepthImage& frame : frames) {
      const float r = frame.metres[i];
      if (!std::isfinite(r) || r <= 0) continue;
      sum += r - expected;
      ++count;
    }
    if (count >= options.min_frames)
      offsets[i] = static_cast<float>(sum / static_cast<double>(count));
  }
  return offsets;
}

}  // namespace stepmap::calib
