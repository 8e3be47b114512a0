#include "core/frame_checks.h"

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
  return ok_status();
}

}  // namespace stepmap
