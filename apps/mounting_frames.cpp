#include "stepmap/apps/mounting_frames.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <utility>

#include "stepmap/core/camera.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"

namespace stepmap::apps {

Result<localize::SensorFrames> head_camera_frames(const Recording& recording,
                                                  const CalibrateMountingOptions& o) {
  localize::SensorFramesOptions frames_options;
  frames_options.sensor = o.sensor;
  frames_options.kinds = {"camera"};
  frames_options.offset_s = o.offset;
  if (!recording.robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) return model.error();
    frames_options.robot = std::move(*model);
  }
  auto sensor = localize::sensor_frames(recording, frames_options);
  if (!sensor) return sensor.error();
  if (!sensor->body_track)
    return make_error("'" + sensor->sensor.name + "' is not on a mocap body");
  return sensor;
}

std::vector<localize::MountingFrame> collect_mounting_frames(
    const localize::SensorFrames& sensor, const localize::PoseHistory& obstacle_track,
    const localize::SmoothingWindows& head_windows,
    const localize::SmoothingWindows& obstacle_windows, const ColourClass& cls,
    const std::vector<ColourClass>& classes, const CalibrateMountingOptions& o,
    std::size_t& hidden) {
  const Pose T_body_sensor = sensor.T_body_sensor;
  const CameraModel& camera = sensor.calibration.camera;
  std::vector<localize::MountingFrame> frames;
  for (const localize::SensorFrame& f : sensor.frames) {
    auto T_world_body = sensor.body_track->smoothed_at_mocap_time(
        f.stamp + o.offset, head_windows.position_s, head_windows.rotation_s);
    auto T_world_obstacle = obstacle_track.smoothed_at_mocap_time(
        f.stamp + o.offset, obstacle_windows.position_s, obstacle_windows.rotation_s);
    if (!T_world_body || !T_world_obstacle) continue;
    auto image = read_image_rgb8(f.file);
    if (!image) {
      spdlog::warn("frame {}: {}; skipped", f.index, image.message());
      continue;
    }
    if (image->width != camera.width || image->height != camera.height) {
      spdlog::warn("frame {}: image is {}x{}, the camera {}x{}; skipped", f.index, image->width,
                   image->height, camera.width, camera.height);
      continue;
    }
    localize::MountingFrame frame;
    frame.T_world_body = *T_world_body;
    frame.T_world_obstacle = *T_world_obstacle;
    frame.stamp = f.stamp;
    // Outline points whose floor the robot's legs hide (under the current mounting) are the
    // legs' outline, not the obstacle's.
    const Pose T_world_cam = *T_world_body * T_body_sensor;
    const Eigen::Vector3d eye = T_world_cam.translation();
    for (const Eigen::Vector2d& p : localize::class_outline(*image, cls, classes)) {
      double x = 0, y = 0;
      undistort_normalized(camera.distortion, (p.x() - camera.cx) / camera.fx,
                           (p.y() - camera.cy) / camera.fy, x, y);
      const Eigen::Vector3d d = T_world_cam.linear() * Eigen::Vector3d(x, y, 1);
      if (!(d.z() < 0)) continue;
      const Eigen::Vector3d hit = eye - (eye.z() - o.height) / d.z() * d;
      if (f.body && line_of_sight_blocked(eye, hit.x(), hit.y(), *f.body, o.body_margin)) {
        ++hidden;
        continue;
      }
      frame.outline.push_back(p);
    }
    if (!frame.outline.empty()) frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace stepmap::apps
