// `stepmap calibrate mounting`: a head camera's mounting from a mocap-tracked obstacle.
#include "stepmap/apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/mounting_frames.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/recording.h"
#include "stepmap/localize/mounting.h"
#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/sensor_frames.h"

namespace stepmap::apps {

namespace {

// Whether `size` is LENGTH,WIDTH in metres (both positive), into length and width.
bool parse_size(const std::string& size, double& length, double& width) {
  char comma = 0;
  std::istringstream in(size);
  if (!(in >> length >> comma >> width) || comma != ',' || !(length > 0) || !(width > 0))
    return false;
  return true;
}

// The fit's figures: frames, points, the edge rms before and after, the change and its sigma.
void print_fit(const localize::SensorFrames& sensor, const localize::MountingFit& fit,
               const Pose& T_body_sensor, std::size_t hidden) {
  const Pose change = T_body_sensor.inverse() * fit.T_body_sensor;
  const Eigen::AngleAxisd turn(change.linear());
  std::printf(
      "mounting of %s on %s: from %zu frames, %zu outline points (%zu hidden by the robot): "
      "edge rms %.2f mm -> %.2f mm; moved %.2f mm and %.3f deg; sigma %.2f %.2f %.2f mm, %.3f %.3f "
      "%.3f deg\n",
      sensor.sensor.name.c_str(), sensor.sensor.body.c_str(), fit.frames, fit.points, hidden,
      1e3 * fit.rms_before_m, 1e3 * fit.rms_after_m, 1e3 * change.translation().norm(),
      turn.angle() * 180 / std::numbers::pi, 1e3 * fit.sigma[0], 1e3 * fit.sigma[1],
      1e3 * fit.sigma[2], fit.sigma[3] * 180 / std::numbers::pi,
      fit.sigma[4] * 180 / std::numbers::pi, fit.sigma[5] * 180 / std::numbers::pi);
}

}  // namespace

int run_calibrate_mounting(const CalibrateMountingOptions& o) {
  double length = 0, width = 0;
  if (!parse_size(o.size, length, width)) {
    spdlog::error("calibrate mounting: --size '{}' is not LENGTH,WIDTH in metres", o.size);
    return kExitUsage;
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
  auto sensor = head_camera_frames(*recording, o);
  if (!sensor) {
    spdlog::error("calibrate mounting: {}", sensor.message());
    return kExitUsage;
  }
  const localize::PoseHistory obstacle_track =
      localize::body_track(*recording, *obstacle, o.offset);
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
  std::size_t hidden = 0;
  std::vector<localize::MountingFrame> frames = collect_mounting_frames(
      *sensor, obstacle_track, *head_windows, *obstacle_windows, *cls, *classes, o, hidden);
  localize::MountingOptions options;
  options.length = length;
  options.width = width;
  options.height = o.height;
  auto fit = localize::refine_mounting(camera, frames, T_body_sensor, options);
  if (!fit) {
    spdlog::error("calibrate mounting: {}", fit.message());
    return kExitNotMet;
  }
  print_fit(*sensor, *fit, T_body_sensor, hidden);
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
