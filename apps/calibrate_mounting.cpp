// `stepmap calibrate mounting`: a head camera's mounting from a mocap-tracked obstacle.
#include "apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <numbers>
#include <vector>

#include "apps/exit_codes.h"
#include "apps/sensor_frames.h"
#include "core/calibration_file.h"
#include "core/colour_classes.h"
#include "core/image_io.h"
#include "core/mocap_body.h"
#include "core/recording.h"
#include "core/robot_body.h"
#include "core/robot_model.h"
#include "localize/mounting.h"
#include "localize/pose_history.h"

namespace stepmap::apps {

int run_calibrate_mounting(const CalibrateMountingOptions& o) {
  double length = 0, width = 0;
  {
    char comma = 0;
    std::istringstream in(o.size);
    if (!(in >> length >> comma >> width) || comma != ',' || !(length > 0) || !(width > 0)) {
      spdlog::error("calibrate mounting: --size '{}' is not LENGTH,WIDTH in metres", o.size);
      return kExitUsage;
    }
  }
  auto classes = read_colour_classes(o.classes);
  if (!classes) {
    spdlog::error("calibrate mounting: {}", classes.message());
    return kExitUsage;
  }
  const auto cls = std::find_if(classes->begin(), classes->end(),
                                [&](const ColourClass& c) { return c.name == o.colour_class; });
  if (cls == classes->end()) {
    spdlog::error("calibrate mounting: no class '{}' in {}", o.colour_class, o.classes);
    return kExitUsage;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("calibrate mounting: {}", recording.message());
    return kExitUsage;
  }
  const MocapBody* obstacle = recording->body(o.obstacle);
  if (!obstacle) {
    spdlog::error("calibrate mounting: no body '{}' in {}", o.obstacle,
                  (recording->root / "bodies.yaml").string());
    return kExitUsage;
  }
  SensorFramesOptions frames_options;
  frames_options.sensor = o.sensor;
  frames_options.kinds = {"camera"};
  frames_options.offset_s = o.offset;
  if (!recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) {
      spdlog::error("calibrate mounting: {}", model.message());
      return kExitUsage;
    }
    frames_options.robot = std::move(*model);
  }
  auto sensor = sensor_frames(*recording, frames_options);
  if (!sensor) {
    spdlog::error("calibrate mounting: {}", sensor.message());
    return kExitUsage;
  }
  if (!sensor->body_track) {
    spdlog::error("calibrate mounting: '{}' is not on a mocap body", sensor->sensor.name);
    return kExitUsage;
  }
  const localize::PoseHistory obstacle_track = body_track(*recording, *obstacle, o.offset);
  // Both tracks smoothed, each with the windows cross-validation picks for it: the head's
  // interpolated rotation noise (about 2 mrad with the simulator's markers) is 4 mm on the floor
  // 2 m ahead, more than the mounting error sought.
  auto head_windows = sensor->body_track->choose_smoothing_windows();
  auto obstacle_windows = obstacle_track.choose_smoothing_windows();
  if (!head_windows || !obstacle_windows) {
    spdlog::error("calibrate mounting: {}",
                  !head_windows ? head_windows.message() : obstacle_windows.message());
    return kExitNotMet;
  }
  std::printf(
      "track smoothing (cross-validated): head +- %.0f / %.0f ms, obstacle +- %.0f / %.0f "
      "ms (position / rotation)\n",
      1e3 * head_windows->position_s, 1e3 * head_windows->rotation_s,
      1e3 * obstacle_windows->position_s, 1e3 * obstacle_windows->rotation_s);
  const Pose T_body_sensor = sensor->T_body_sensor;
  const CameraModel& camera = sensor->calibration.camera;
  std::vector<localize::MountingFrame> frames;
  std::size_t hidden = 0;
  for (const SensorFrame& f : sensor->frames) {
    auto T_world_body = sensor->body_track->smoothed_at_mocap_time(
        f.stamp + o.offset, head_windows->position_s, head_windows->rotation_s);
    auto T_world_obstacle = obstacle_track.smoothed_at_mocap_time(
        f.stamp + o.offset, obstacle_windows->position_s, obstacle_windows->rotation_s);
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
    for (const Eigen::Vector2d& p : localize::class_outline(*image, *cls, *classes)) {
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
  localize::MountingOptions options;
  options.length = length;
  options.width = width;
  options.height = o.height;
  auto fit = localize::refine_mounting(camera, frames, T_body_sensor, options);
  if (!fit) {
    spdlog::error("calibrate mounting: {}", fit.message());
    return kExitNotMet;
  }
  const Pose change = T_body_sensor.inverse() * fit->T_body_sensor;
  const Eigen::AngleAxisd turn(change.linear());
  std::printf(
      "mounting of %s on %s: from %zu frames, %zu outline points (%zu hidden by the robot): "
      "edge rms %.2f mm -> %.2f mm; moved %.2f mm and %.3f deg; sigma %.2f %.2f %.2f mm, %.3f %.3f "
      "%.3f deg\n",
      sensor->sensor.name.c_str(), sensor->sensor.body.c_str(), fit->frames, fit->points, hidden,
      1e3 * fit->rms_before_m, 1e3 * fit->rms_after_m, 1e3 * change.translation().norm(),
      turn.angle() * 180 / std::numbers::pi, 1e3 * fit->sigma[0], 1e3 * fit->sigma[1],
      1e3 * fit->sigma[2], fit->sigma[3] * 180 / std::numbers::pi,
      fit->sigma[4] * 180 / std::numbers::pi, fit->sigma[5] * 180 / std::numbers::pi);
  std::vector<MocapBody> bodies = recording->bodies;
  for (MocapBody& b : bodies) {
    if (b.name == sensor->sensor.body) b.T_body_sensor = fit->T_body_sensor;
  }
  const std::string out = o.out.empty() ? (recording->root / "bodies.yaml").string() : o.out;
  if (auto ok = write_bodies(out, bodies); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s\n", out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
