// `stepmap calibrate camera|floor|extrinsics|mounting|tof` and `stepmap mocap info|convert`:
// their options.
#include <memory>

#include "stepmap/apps/calibrate.h"
#include "stepmap/apps/cli.h"

namespace stepmap::apps {

namespace {

void add_camera_and_floor(CLI::App& calibrate, Commands& commands) {
  auto camera = std::make_shared<CalibrateCameraOptions>();
  auto* camera_cmd =
      calibrate.add_subcommand("camera", "Intrinsics from chessboard images (Zhang)");
  camera_cmd->add_option("--images", camera->images, "Folder of chessboard images")->required();
  camera_cmd->add_option("--board", camera->board, "Inner corners COLSxROWS")
      ->capture_default_str();
  camera_cmd->add_option("--square", camera->square, "Square size [m]")
      ->capture_default_str()
      ->check(finite_positive(100));
  camera_cmd->add_flag("--fix-aspect", camera->fix_aspect, "Keep fx = fy");
  camera_cmd->add_flag("--rational", camera->rational, "8-coefficient rational distortion model");
  camera_cmd->add_flag("--zero-tangent", camera->zero_tangent, "No tangential distortion");
  camera_cmd->add_option("--out", camera->out, "Calibration file (OpenCV YAML)")
      ->capture_default_str();
  camera_cmd->add_option("--ros-yaml", camera->ros_yaml, "Also write ROS camera_info YAML");
  commands.add(camera_cmd, [camera] { return run_calibrate_camera(*camera); });

  auto floor = std::make_shared<CalibrateFloorOptions>();
  auto* floor_cmd =
      calibrate.add_subcommand("floor", "A fixed camera's pose from a board on the floor");
  floor_cmd->add_option("--image", floor->images, "Image(s) of the board (repeat for more frames)")
      ->required();
  floor_cmd->add_option("--calib", floor->calib, "The camera's calibration file")->required();
  floor_cmd->add_option("--board", floor->board, "Inner corners COLSxROWS")->capture_default_str();
  floor_cmd->add_option("--square", floor->square, "Square size [m]")
      ->capture_default_str()
      ->check(finite_positive(100));
  floor_cmd
      ->add_option("--board-pose", floor->board_pose,
                   "Board's first inner corner on the floor and heading: x,y,yaw_deg")
      ->capture_default_str();
  floor_cmd->add_option("--out", floor->out, "Calibration file with T_world_cam")
      ->capture_default_str();
  commands.add(floor_cmd, [floor] { return run_calibrate_floor(*floor); });
}

void add_extrinsics_and_mounting(CLI::App& calibrate, Commands& commands) {
  auto extrinsics = std::make_shared<CalibrateExtrinsicsOptions>();
  auto* extrinsics_cmd = calibrate.add_subcommand(
      "extrinsics", "T_body_sensor by hand-eye calibration over a recording of a fixed board");
  extrinsics_cmd->add_option("--recording", extrinsics->recording, "Recording folder")->required();
  extrinsics_cmd->add_option("--sensor", extrinsics->sensor, "Camera name in sensors.yaml")
      ->required();
  extrinsics_cmd->add_option("--board", extrinsics->board, "Inner corners COLSxROWS")
      ->capture_default_str();
  extrinsics_cmd->add_option("--square", extrinsics->square, "Square size [m]")
      ->capture_default_str()
      ->check(finite_positive(100));
  extrinsics_cmd->add_option("--offset", extrinsics->offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str()
      ->check(finite_number());
  extrinsics_cmd->add_option("--out", extrinsics->out,
                             "bodies.yaml to write (default: the recording's)");
  commands.add(extrinsics_cmd, [extrinsics] { return run_calibrate_extrinsics(*extrinsics); });

  auto mounting = std::make_shared<CalibrateMountingOptions>();
  auto* mounting_cmd = calibrate.add_subcommand(
      "mounting", "A head camera's T_body_sensor refined from a mocap-tracked obstacle");
  mounting_cmd->add_option("--recording", mounting->recording, "Recording folder")->required();
  mounting_cmd->add_option("--sensor", mounting->sensor, "Camera name (default: the first)");
  mounting_cmd->add_option("--obstacle", mounting->obstacle, "The obstacle's mocap body")
      ->required();
  mounting_cmd
      ->add_option("--size", mounting->size,
                   "The obstacle's footprint LENGTH,WIDTH [m] along its body's x and y")
      ->required();
  mounting_cmd->add_option("--height", mounting->height, "The obstacle's top above the floor [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100));
  mounting_cmd->add_option("--classes", mounting->classes, "Colour thresholds file")->required();
  mounting_cmd->add_option("--class", mounting->colour_class, "The obstacle's colour class")
      ->required();
  mounting_cmd->add_option("--offset", mounting->offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str()
      ->check(finite_number());
  mounting_cmd->add_option("--robot", mounting->robot, "hrp2, nao or a robot YAML (its legs)")
      ->capture_default_str();
  mounting_cmd->add_option("--out", mounting->out,
                           "bodies.yaml to write (default: the recording's)");
  commands.add(mounting_cmd, [mounting] { return run_calibrate_mounting(*mounting); });
}

}  // namespace

void add_calibrate_commands(CLI::App& app, Commands& commands) {
  auto* calibrate = app.add_subcommand("calibrate", "Calibrate cameras and their mocap bodies");
  calibrate->require_subcommand(1);
  add_camera_and_floor(*calibrate, commands);
  add_extrinsics_and_mounting(*calibrate, commands);

  auto tof = std::make_shared<CalibrateTofOptions>();
  auto* tof_cmd =
      calibrate->add_subcommand("tof", "The ToF camera's offset mask from frames of a flat wall");
  tof_cmd->add_option("--frames", tof->frames, "Folder with frames.csv and range TIFFs of the wall")
      ->required();
  tof_cmd->add_option("--calib", tof->calib, "The ToF camera's calibration file")->required();
  tof_cmd
      ->add_option("--wall-distance", tof->wall_distance,
                   "The wall's distance along the optical axis [m]")
      ->required()
      ->check(finite_positive(1000));
  tof_cmd->add_option("--interval", tof->interval, "The mask holds within +- this of the wall [m]")
      ->capture_default_str()
      ->check(finite_positive(1000));
  tof_cmd->add_option("--out", tof->out, "Calibration file to write (with the mask beside it)")
      ->required();
  commands.add(tof_cmd, [tof] { return run_calibrate_tof(*tof); });

  auto mocap = app.add_subcommand("mocap", "Motion-capture files (.trc, .c3d)");
  mocap->require_subcommand(1);
  auto files = std::make_shared<std::pair<std::string, std::string>>();  // in, out
  auto* info_cmd = mocap->add_subcommand("info", "Rate, frames, markers and gaps of a file");
  info_cmd->add_option("file", files->first, "A .trc or .c3d file")->required();
  commands.add(info_cmd, [files] { return run_mocap_info(files->first); });
  auto* convert_cmd = mocap->add_subcommand("convert", "Convert between .trc and .c3d");
  convert_cmd->add_option("in", files->first, "Input .trc or .c3d")->required();
  convert_cmd->add_option("out", files->second, "Output .trc or .c3d")->required();
  commands.add(convert_cmd, [files] { return run_mocap_convert(files->first, files->second); });
}

}  // namespace stepmap::apps
