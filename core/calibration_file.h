#pragma once
// Camera calibration files (DESIGN.md, Conventions/Calibration files): OpenCV FileStorage YAML
// with the keys OpenCV's calibration sample writes (image_width, image_height, camera_matrix,
// distortion_coefficients, avg_reprojection_error, per_view_reprojection_errors), the board
// that produced it, and kind-specific additions: a fixed camera's floor pose (T_world_cam, 4x4).
// Also written as ROS camera_info YAML for ROS tools.
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/pose.h"

namespace stepmap {

struct CameraCalibration {
  CameraModel camera;
  double rms_px = 0;                      // avg_reprojection_error
  std::vector<double> per_view_rms_px;    // per_view_reprojection_errors
  int flags = 0;                          // OpenCV calibration flags used
  int board_width = 0, board_height = 0;  // inner corners
  double square_size_m = 0;
  int distortion_terms = 5;         // 4, 5 or 8 coefficients written
  std::optional<Pose> T_world_cam;  // floor pose of a fixed camera
  double floor_rms_px = 0;          // reprojection error of the floor-pose fit
  double depth_scale = 0;           // depth cameras: counts per metre of their 16-bit PNGs
  // ToF: the per-pixel offset mask (a float TIFF beside the file) and the range interval it holds
  // for.
  std::string offset_mask;
  double offset_valid_near = 0, offset_valid_far = 0;
  std::string calibration_time;  // written when set (simulated files leave it out)
};

Result<CameraCalibration> read_calibration(const std::string& path);
Status write_calibration(const std::string& path, const CameraCalibration& calibration);
Status write_ros_camera_info(const std::string& path, const CameraCalibration& calibration,
                             const std::string& camera_name);

}  // namespace stepmap
