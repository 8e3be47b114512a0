#pragma once
// A recording's sensor, frame by frame, as mapping needs it: its calibration, and for each frame
// the file, where the sensor was (its mocap body's track through the pose history and
// T_body_sensor, or its fixed floor pose) and the robot's own body at that time (from robot.csv
// and the head's pose), or why either is unknown. Shared by `map depth`, `map camera` and programs
// that replay a recording through the mapping API (examples/online_mapping).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/pose_history.h"

namespace stepmap::localize {

struct SensorFrame {
  std::uint32_t index = 0;
  double stamp = 0;  // the sensor's clock [s]
  std::string file;  // the frame's first file column
  Result<Pose> T_world_sensor = make_error("no pose");
  Result<Pose> T_world_body = make_error("no body pose");  // the sensor's mocap body (the head)
  // The robot's boxes at the frame's stamp (empty when the body filter is off or unavailable).
  Result<std::vector<BodyBox>> body = std::vector<BodyBox>{};
};

struct SensorFrames {
  SensorEntry sensor;
  CameraCalibration calibration;
  std::filesystem::path calibration_dir;  // files the calibration names are relative to it
  bool has_robot_body = false;            // robot boxes computed per frame
  std::vector<SensorFrame> frames;
  // The sensor's mocap body track and its mounting (a fixed sensor has none): the sensor's pose at
  // any mocap time, as the clock-offset estimate queries it.
  std::optional<PoseHistory> body_track;
  Pose T_body_sensor = Pose::Identity();
};

struct SensorFramesOptions {
  std::string sensor;              // name; empty: the first of `kinds`
  std::vector<std::string> kinds;  // accepted sensor kinds
  double offset_s = 0;             // sensor-to-mocap clock offset
  // The robot description for the body boxes; empty: none computed.
  std::optional<RobotModel> robot;
};

// A mocap body's track over the whole recording (frames where fewer than three of its markers
// are seen are left out), queried at sensor times with the offset.
PoseHistory body_track(const Recording& recording, const MocapBody& body, double offset_s);

// Errors: no such sensor (or not of an accepted kind), an unreadable calibration, a sensor with
// neither a mocap body nor a floor pose, a body without T_body_sensor.
Result<SensorFrames> sensor_frames(const Recording& recording, const SensorFramesOptions& options);

}  // namespace stepmap::localize
