#pragma once
// The calibration commands (`stepmap calibrate camera|floor|extrinsics|mounting|tof`) and the
// mocap file commands: each command's options and entry point, one file of apps/ each. An entry
// point returns the process's exit code (apps/exit_codes.h) and reports errors on standard error.
#include <string>
#include <vector>

namespace stepmap::apps {

struct CalibrateCameraOptions {
  std::string images, board = "9x6", out = "calib.yaml", ros_yaml;
  double square = 0.025;
  bool fix_aspect = false, rational = false, zero_tangent = false;
};
// `stepmap calibrate camera`: Zhang's method over a folder of chessboard images.
int run_calibrate_camera(const CalibrateCameraOptions& options);

struct CalibrateFloorOptions {
  std::vector<std::string> images;
  std::string calib, board = "13x12", board_pose = "0,0,0", out = "floor.yaml";
  double square = 0.05;
};
// `stepmap calibrate floor`: a fixed camera's pose from a board lying on the floor.
int run_calibrate_floor(const CalibrateFloorOptions& options);

struct CalibrateExtrinsicsOptions {
  std::string recording, sensor, board = "9x6", out;
  double square = 0.025;
  double offset = 0.0;  // sensor-to-mocap clock offset [s]
};
// `stepmap calibrate extrinsics`: T_body_sensor by hand-eye calibration over a recording of a
// fixed board seen by a mocap-tracked camera.
int run_calibrate_extrinsics(const CalibrateExtrinsicsOptions& options);

struct CalibrateMountingOptions {
  std::string recording, sensor, obstacle, size, classes, colour_class, out;
  double offset = 0.0;         // sensor-to-mocap clock offset [s]
  double height = 0.0;         // the obstacle's top above the floor [m]
  std::string robot = "hrp2";  // its legs may hide the obstacle (robot.csv + the head's pose)
  double body_margin = 0.05;
};
// `stepmap calibrate mounting`: a head camera's T_body_sensor refined from a mocap-tracked
// obstacle of known size on the floor (paper 000's marker-equipped obstacle).
int run_calibrate_mounting(const CalibrateMountingOptions& options);

struct CalibrateTofOptions {
  std::string frames, calib, out;
  double wall_distance = 0;  // m, along the optical axis (the wall faces the sensor squarely)
  double interval = 0.5;     // the mask holds for ranges within +- this of the wall [m]
};
// `stepmap calibrate tof`: the per-pixel offset mask from frames of a flat wall.
int run_calibrate_tof(const CalibrateTofOptions& options);

// `stepmap mocap info FILE` and `stepmap mocap convert IN OUT`.
int run_mocap_info(const std::string& path);
int run_mocap_convert(const std::string& in, const std::string& out);

}  // namespace stepmap::apps
