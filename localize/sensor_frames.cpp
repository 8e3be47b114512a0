#include "stepmap/localize/sensor_frames.h"

#include <algorithm>

#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/rigid_body.h"

namespace stepmap::localize {

PoseHistory body_track(const Recording& recording, const MocapBody& body, double offset_s) {
  const MocapTrial& trial = recording.mocap.trial;
  PoseHistoryOptions history_options;
  history_options.capacity = trial.frame_count() + 1;
  history_options.sensor_to_mocap_offset_s = offset_s;
  history_options.max_gap_s = 3.5 / trial.rate_hz;
  PoseHistory history(history_options);
  const auto columns = marker_columns(body, trial);
  for (std::size_t f = 0; f < trial.frame_count(); ++f) {
    auto fit = fit_body_in_frame(body, trial, columns, f);
    if (fit) (void)history.push(trial.times[f], fit->T_world_body);
  }
  return history;
}

Result<SensorFrames> sensor_frames(const Recording& recording, const SensorFramesOptions& o) {
  const auto accepted = [&](const std::string& kind) {
    return std::find(o.kinds.begin(), o.kinds.end(), kind) != o.kinds.end();
  };
  const SensorEntry* sensor = nullptr;
  for (const SensorEntry& s : recording.sensors) {
    if ((o.sensor.empty() && accepted(s.kind)) || s.name == o.sensor) {
      sensor = &s;
      break;
    }
  }
  std::string kinds;
  for (const auto& k : o.kinds) kinds += (kinds.empty() ? "" : " or ") + k;
  if (!sensor || !accepted(sensor->kind)) {
    return make_error("no " + kinds + " sensor" + (o.sensor.empty() ? "" : " '" + o.sensor + "'") +
                      " in " + (recording.root / "sensors.yaml").string());
  }
  SensorFrames out;
  out.sensor = *sensor;
  const auto calibration_path = recording.root / sensor->calibration;
  auto calibration = read_calibration(calibration_path.string());
  if (!calibration) return calibration.error();
  out.calibration = std::move(*calibration);
  out.calibration_dir = calibration_path.parent_path();
  const MocapBody* body = sensor->body.empty() ? nullptr : recording.body(sensor->body);
  if (!body && !out.calibration.T_world_cam) {
    return make_error("sensor '" + sensor->name + "' has neither a mocap body nor a floor pose");
  }
  if (body && !body->T_body_sensor) {
    return make_error("body '" + body->name +
                      "' has no T_body_sensor (run stepmap calibrate extrinsics)");
  }
  PoseHistory history = body ? body_track(recording, *body, o.offset_s) : PoseHistory();
  out.has_robot_body = o.robot && body && !recording.robot.states.empty();
  const auto it = recording.frames.find(sensor->name);
  if (it == recording.frames.end())
    return make_error("sensor '" + sensor->name + "' has no frames");
  for (const FrameEntry& entry : it->second) {
    SensorFrame f;
    f.index = entry.index;
    f.stamp = entry.t;
    f.file = recording.frame_file(sensor->name, entry).string();
    if (body) {
      f.T_world_body = history.at_sensor_time(entry.t);
      f.T_world_sensor = f.T_world_body ? Result<Pose>(*f.T_world_body * *body->T_body_sensor)
                                        : Result<Pose>(f.T_world_body.error());
      // robot.csv is stamped on the robot's clock, taken as the sensor's: their offset (a few
      // ms) moves a swinging foot by millimetres, inside the filters' margins.
      if (out.has_robot_body && f.T_world_body) {
        f.body = body_from_log(*o.robot, recording.robot, *f.T_world_body, entry.t);
      }
    } else {
      f.T_world_sensor = *out.calibration.T_world_cam;
    }
    out.frames.push_back(std::move(f));
  }
  if (body) {
    out.body_track = std::move(history);
    out.T_body_sensor = *body->T_body_sensor;
  }
  return out;
}

}  // namespace stepmap::localize
