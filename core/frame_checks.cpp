#include "stepmap/core/frame_checks.h"

#include <string>

namespace stepmap {

Status check_floor_camera_frame(const CameraModel& camera, const ImageRGB8View& image,
                                const Pose& T_world_cam, const GridSpec& grid) {
  STEPMAP_TRY(validate(camera));
  STEPMAP_TRY(validate(grid));
  if (image.width != camera.width || image.height != camera.height) {
    return make_error("image is " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " but the camera calibration is " +
                      std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  const std::size_t expected = std::size_t{image.width} * image.height * 3;
  if (image.pixels.size() != expected) {
    return make_error("image holds " + std::to_string(image.pixels.size()) + " bytes, expected " +
                      std::to_string(expected) + " for " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " RGB8");
  }
  STEPMAP_TRY(validate_pose(T_world_cam, "T_world_cam"));
  if (!(T_world_cam.translation().z() > 0.0)) {
    return make_error(
        "T_world_cam puts the camera at z = " + std::to_string(T_world_cam.translation().z()) +
        " m, not above the floor (z = 0)");
  }
  // The view must reach the floor: some ray through the image's corners or centre points down.
  const Eigen::Matrix3d R = T_world_cam.linear();
  const double corners[5][2] = {{0, 0},
                                {camera.width - 1.0, 0},
                                {0, camera.height - 1.0},
                                {camera.width - 1.0, camera.height - 1.0},
                                {camera.cx, camera.cy}};
  bool sees_floor = false;
  for (const auto& c : corners) {
    double x = 0, y = 0;
    undistort_normalized(camera.distortion, (c[0] - camera.cx) / camera.fx,
                         (c[1] - camera.cy) / camera.fy, x, y);
    sees_floor = sees_floor || (R * Eigen::Vector3d(x, y, 1.0)).z() < 0;
  }
  if (!sees_floor) {
    return make_error("T_world_cam looks above the horizon: no ray of the image reaches the floor");
  }
  return ok_status();
}

}  // namespace stepmap
