// stepmap: online environment reconstruction and footstep planning for biped robots.
#include <spdlog/spdlog.h>

#include <cstdio>

#include <CLI/CLI.hpp>

#include "apps/calibrate.h"
#include "apps/demo.h"
#include "apps/demo_warp.h"
#include "apps/devices.h"
#include "apps/map_camera.h"
#include "apps/map_depth.h"
#include "apps/overhead.h"
#include "apps/plan.h"
#include "apps/run_overhead.h"
#include "sim/recorder.h"

int main(int argc, char** argv) {
  CLI::App app{"stepmap: online floor mapping and footstep planning for biped robots"};
  app.require_subcommand(1);
  spdlog::set_pattern("stepmap: %^%l%$: %v");

  bool json = false;
  auto* devices =
      app.add_subcommand("devices", "List Vulkan devices and what the kernels use of them");
  devices->add_flag("--json", json, "Machine-readable output");

  stepmap::apps::DemoOptions demo;
  auto* demo_cmd = app.add_subcommand(
      "demo",
      "The main job, paper 000's closed loop: the HRP-2 walks to a moving goal through a room "
      "whose obstacles move, mapping on Vulkan and replanning at every step");
  demo_cmd->add_option("--scene", demo.scene, "Embedded scene or scene YAML")
      ->capture_default_str();
  demo_cmd->add_option("--robot", demo.robot, "hrp2, nao or a robot YAML")->capture_default_str();
  demo_cmd->add_option("--seed", demo.seed, "Noise seed")->capture_default_str();
  demo_cmd->add_option("--steps", demo.steps, "At most this many steps")->capture_default_str();
  demo_cmd->add_option("--grid", demo.grid, "Map grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  demo_cmd->add_option("--epsilon", demo.epsilon, "Planner heuristic weight")
      ->capture_default_str();
  demo_cmd->add_option("--device", demo.device,
                       "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  demo_cmd
      ->add_option("--backend", demo.backend,
                   "vulkan (both paths on the device) or reference (their scalar oracles)")
      ->capture_default_str();
  demo_cmd
      ->add_option("--range-sensor", demo.range_sensor,
                   "depth (Kinect-like Z-depth) or tof (SwissRanger-like, offset mask "
                   "calibrated on a wall at set-up)")
      ->capture_default_str();
  demo_cmd->add_flag("--validate", demo.validate, "Run with the Vulkan validation layer");
  demo_cmd->add_option("--expansions", demo.expansions,
                       "Plan with this many expansions per replan instead of the step cycle's "
                       "deadline (reproducible runs)");
  demo_cmd->add_flag("!--no-video", demo.video, "Keyframes only, no MP4");
  demo_cmd->add_option("--keep-frames", demo.keep_frames,
                       "Write the maps of the first N frames to OUT/frames/ (to compare backends)");
  demo_cmd->add_option("--out", demo.out, "Output folder")->capture_default_str();

  stepmap::apps::WarpDemoOptions warp_demo;
  auto* warp_cmd = app.add_subcommand(
      "warp-demo", "Warp a walking camera's frames onto the lab floor and write the mosaic");
  warp_cmd->add_option("--out", warp_demo.out_dir, "Output folder")->capture_default_str();
  warp_cmd->add_option("--backend", warp_demo.backend, "vulkan or reference")
      ->capture_default_str();
  warp_cmd->add_option("--device", warp_demo.device,
                       "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  warp_cmd->add_option("--grid", warp_demo.grid, "Floor grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  warp_cmd->add_option("--frames", warp_demo.frames, "Frames along the walk")
      ->capture_default_str();
  warp_cmd->add_flag("--validate", warp_demo.validate, "Run with the Vulkan validation layer");

  stepmap::apps::PlanOptions plan;
  auto* plan_cmd =
      app.add_subcommand("plan", "Plan footsteps on an occupancy grid and/or a height map");
  plan_cmd->add_option("--map", plan.map, "Occupancy grid (map_server YAML)");
  plan_cmd->add_option("--height", plan.height, "Height map (YAML with a float TIFF layer)");
  plan_cmd->add_option("--start", plan.start, "Start stance x,y,theta[,left|right]")->required();
  plan_cmd->add_option("--goal", plan.goal, "Goal stance x,y,theta")->required();
  plan_cmd->add_option("--robot", plan.robot, "hrp2, nao or a robot YAML")->capture_default_str();
  plan_cmd->add_option("--deadline-ms", plan.deadline_ms,
                       "Planning deadline (default: one step cycle)");
  plan_cmd->add_option("--epsilon", plan.epsilon, "Heuristic weight (1 = optimal)")
      ->capture_default_str();
  plan_cmd->add_flag("--anytime", plan.anytime, "Lower epsilon to 1 while time remains");
  plan_cmd->add_flag("--free-space-heuristic", plan.free_space_heuristic,
                     "Add the free-space cost table to the heuristic (exact on an empty floor: the "
                     "bound holds; built in ~2 s at the default lattice)");
  plan_cmd->add_flag("--heading-heuristic", plan.heading_heuristic,
                     "Add the heading field to the heuristic (counts the turns that walls force; "
                     "a proven bound; seeded per goal, tens of ms on a 4 m room)");
  plan_cmd->add_flag("--flat-obstacles", plan.flat_obstacles,
                     "Occupied cells without heights are flat (may be stepped over, never on)");
  plan_cmd->add_option("--out", plan.out, "plan.json")->capture_default_str();
  plan_cmd->add_option("--png", plan.png, "Draw the plan on the map");

  auto* calibrate = app.add_subcommand("calibrate", "Calibrate cameras and their mocap bodies");
  calibrate->require_subcommand(1);
  stepmap::apps::CalibrateCameraOptions camera;
  auto* camera_cmd =
      calibrate->add_subcommand("camera", "Intrinsics from chessboard images (Zhang)");
  camera_cmd->add_option("--images", camera.images, "Folder of chessboard images")->required();
  camera_cmd->add_option("--board", camera.board, "Inner corners COLSxROWS")->capture_default_str();
  camera_cmd->add_option("--square", camera.square, "Square size [m]")->capture_default_str();
  camera_cmd->add_flag("--fix-aspect", camera.fix_aspect, "Keep fx = fy");
  camera_cmd->add_flag("--rational", camera.rational, "8-coefficient rational distortion model");
  camera_cmd->add_flag("--zero-tangent", camera.zero_tangent, "No tangential distortion");
  camera_cmd->add_option("--out", camera.out, "Calibration file (OpenCV YAML)")
      ->capture_default_str();
  camera_cmd->add_option("--ros-yaml", camera.ros_yaml, "Also write ROS camera_info YAML");

  stepmap::apps::CalibrateFloorOptions floor;
  auto* floor_cmd =
      calibrate->add_subcommand("floor", "A fixed camera's pose from a board on the floor");
  floor_cmd->add_option("--image", floor.images, "Image(s) of the board (repeat for more frames)")
      ->required();
  floor_cmd->add_option("--calib", floor.calib, "The camera's calibration file")->required();
  floor_cmd->add_option("--board", floor.board, "Inner corners COLSxROWS")->capture_default_str();
  floor_cmd->add_option("--square", floor.square, "Square size [m]")->capture_default_str();
  floor_cmd
      ->add_option("--board-pose", floor.board_pose,
                   "Board's first inner corner on the floor and heading: x,y,yaw_deg")
      ->capture_default_str();
  floor_cmd->add_option("--out", floor.out, "Calibration file with T_world_cam")
      ->capture_default_str();

  stepmap::apps::CalibrateExtrinsicsOptions extrinsics;
  auto* extrinsics_cmd = calibrate->add_subcommand(
      "extrinsics", "T_body_sensor by hand-eye calibration over a recording of a fixed board");
  extrinsics_cmd->add_option("--recording", extrinsics.recording, "Recording folder")->required();
  extrinsics_cmd->add_option("--sensor", extrinsics.sensor, "Camera name in sensors.yaml")
      ->required();
  extrinsics_cmd->add_option("--board", extrinsics.board, "Inner corners COLSxROWS")
      ->capture_default_str();
  extrinsics_cmd->add_option("--square", extrinsics.square, "Square size [m]")
      ->capture_default_str();
  extrinsics_cmd->add_option("--offset", extrinsics.offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str();
  extrinsics_cmd->add_option("--out", extrinsics.out,
                             "bodies.yaml to write (default: the recording's)");

  stepmap::apps::CalibrateMountingOptions mounting;
  auto* mounting_cmd = calibrate->add_subcommand(
      "mounting", "A head camera's T_body_sensor refined from a mocap-tracked obstacle");
  mounting_cmd->add_option("--recording", mounting.recording, "Recording folder")->required();
  mounting_cmd->add_option("--sensor", mounting.sensor, "Camera name (default: the first)");
  mounting_cmd->add_option("--obstacle", mounting.obstacle, "The obstacle's mocap body")
      ->required();
  mounting_cmd
      ->add_option("--size", mounting.size,
                   "The obstacle's footprint LENGTH,WIDTH [m] along its body's x and y")
      ->required();
  mounting_cmd->add_option("--height", mounting.height, "The obstacle's top above the floor [m]")
      ->capture_default_str();
  mounting_cmd->add_option("--classes", mounting.classes, "Colour thresholds file")->required();
  mounting_cmd->add_option("--class", mounting.colour_class, "The obstacle's colour class")
      ->required();
  mounting_cmd->add_option("--offset", mounting.offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str();
  mounting_cmd->add_option("--robot", mounting.robot, "hrp2, nao or a robot YAML (its legs)")
      ->capture_default_str();
  mounting_cmd->add_option("--out", mounting.out,
                           "bodies.yaml to write (default: the recording's)");

  stepmap::apps::CalibrateTofOptions tof;
  auto* tof_cmd =
      calibrate->add_subcommand("tof", "The ToF camera's offset mask from frames of a flat wall");
  tof_cmd->add_option("--frames", tof.frames, "Folder with frames.csv and range TIFFs of the wall")
      ->required();
  tof_cmd->add_option("--calib", tof.calib, "The ToF camera's calibration file")->required();
  tof_cmd
      ->add_option("--wall-distance", tof.wall_distance,
                   "The wall's distance along the optical axis [m]")
      ->required();
  tof_cmd->add_option("--interval", tof.interval, "The mask holds within +- this of the wall [m]")
      ->capture_default_str();
  tof_cmd->add_option("--out", tof.out, "Calibration file to write (with the mask beside it)")
      ->required();

  auto* mocap = app.add_subcommand("mocap", "Motion-capture files (.trc, .c3d)");
  mocap->require_subcommand(1);
  std::string mocap_in, mocap_out;
  auto* info_cmd = mocap->add_subcommand("info", "Rate, frames, markers and gaps of a file");
  info_cmd->add_option("file", mocap_in, "A .trc or .c3d file")->required();
  auto* convert_cmd = mocap->add_subcommand("convert", "Convert between .trc and .c3d");
  convert_cmd->add_option("in", mocap_in, "Input .trc or .c3d")->required();
  convert_cmd->add_option("out", mocap_out, "Output .trc or .c3d")->required();

  stepmap::sim::SimulationOptions sim;
  auto* sim_cmd = app.add_subcommand(
      "sim", "Simulate a walking robot's sensors and mocap; write a recording with truth");
  sim_cmd
      ->add_option("--scene", sim.scene,
                   "lab, lab-dynamic, lab-calibration, stairs, overhead, or a scene YAML")
      ->capture_default_str();
  sim_cmd->add_option("--robot", sim.robot,
                      "hrp2, nao or a robot YAML (default: nao for overhead, else hrp2)");
  sim_cmd->add_option("--frames", sim.frames, "Camera frames at 15 Hz (0: the whole walk)")
      ->capture_default_str();
  sim_cmd->add_option("--duration", sim.duration_s, "Seconds (instead of --frames)");
  sim_cmd->add_option("--seed", sim.seed, "Noise seed: the same seed gives the same files")
      ->capture_default_str();
  sim_cmd->add_option("--depth-size", sim.depth_size, "Depth camera: 640x480 or 1280x720")
      ->capture_default_str();
  sim_cmd->add_option("--out", sim.out, "Recording folder")->required();

  auto* map_cmd = app.add_subcommand("map", "Build maps from a recording");
  map_cmd->require_subcommand(1);
  stepmap::apps::MapDepthOptions map_depth;
  auto* map_depth_cmd =
      map_cmd->add_subcommand("depth", "Height map from a depth or ToF sensor (Vulkan)");
  map_depth_cmd->add_option("--recording", map_depth.recording, "Recording folder");
  map_depth_cmd->add_option("--tum", map_depth.tum,
                            "TUM RGB-D folder (depth.txt) instead of a recording");
  map_depth_cmd->add_option("--poses", map_depth.poses,
                            "TUM trajectory (default: DIR/groundtruth.txt)");
  map_depth_cmd->add_option("--calib", map_depth.calib, "Depth camera calibration (TUM input)");
  map_depth_cmd->add_option("--depth-scale", map_depth.depth_scale, "TUM depth counts per metre")
      ->capture_default_str();
  map_depth_cmd->add_option("--sensor", map_depth.sensor,
                            "Sensor name (default: the first tof or depth)");
  map_depth_cmd->add_option("--grid", map_depth.grid, "x0,y0,width_m,height_m,res")
      ->capture_default_str();
  map_depth_cmd->add_option("--offset", map_depth.offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str();
  map_depth_cmd->add_option("--near", map_depth.near, "Nearest valid range [m]")
      ->capture_default_str();
  map_depth_cmd->add_option("--far", map_depth.far, "Farthest valid range [m]")
      ->capture_default_str();
  map_depth_cmd->add_flag("--cumulative", map_depth.cumulative,
                          "Keep each cell's maximum instead of its newest value");
  map_depth_cmd->add_option("--median", map_depth.median, "Median window: 0 none, 1 3x3, 2 5x5")
      ->capture_default_str();
  map_depth_cmd->add_option("--flying", map_depth.flying_jump,
                            "Flying-pixel filter jump, relative (default 0.03 for ToF, 0 = off)");
  map_depth_cmd
      ->add_option("--max-slope", map_depth.max_slope_deg,
                   "Drop points on surfaces steeper than this [deg]; 90 keeps all")
      ->capture_default_str();
  map_depth_cmd->add_option("--robot", map_depth.robot, "hrp2, nao or a robot YAML (body filter)")
      ->capture_default_str();
  map_depth_cmd
      ->add_option("--body-margin", map_depth.body_margin, "Body filter margin around each box [m]")
      ->capture_default_str();
  map_depth_cmd->add_flag("!--no-body-filter", map_depth.body_filter,
                          "Keep the points on the robot's own body");
  map_depth_cmd->add_option("--ply", map_depth.ply,
                            "World point cloud (binary PLY; default OUT/points.ply, - for none)");
  map_depth_cmd->add_option("--device", map_depth.device, "Vulkan device: index or name substring");
  map_depth_cmd->add_option("--out", map_depth.out, "Output folder")->capture_default_str();

  stepmap::apps::MapCameraOptions map_camera;
  auto* map_camera_cmd = map_cmd->add_subcommand(
      "camera", "Floor mosaic, obstacles, blobs and occupancy grid from a head camera (Vulkan)");
  map_camera_cmd->add_option("--recording", map_camera.recording, "Recording folder")->required();
  map_camera_cmd->add_option("--sensor", map_camera.sensor, "Camera name (default: the first)");
  map_camera_cmd->add_option("--classes", map_camera.classes,
                             "Colour thresholds (stepmap segment learn)");
  map_camera_cmd->add_option("--grid", map_camera.grid, "x0,y0,width_m,height_m,res")
      ->capture_default_str();
  map_camera_cmd
      ->add_option("--time-offset", map_camera.time_offset,
                   "Sensor-to-mocap clock offset [s], or auto (estimated from the frames)")
      ->capture_default_str();
  map_camera_cmd
      ->add_option("--time-offset-range", map_camera.time_offset_range,
                   "auto searches 0 +- this [s]")
      ->capture_default_str();
  map_camera_cmd->add_option("--height", map_camera.height_map,
                             "A height map of the room (map depth): auto leaves out what stands "
                             "on the floor");
  map_camera_cmd->add_option("--occupancy-res", map_camera.occupancy_resolution,
                             "Occupancy grid resolution [m] (default: the grid's)");
  map_camera_cmd->add_option("--open", map_camera.open, "Opening element size [cells]")
      ->capture_default_str();
  map_camera_cmd->add_option("--robot", map_camera.robot, "hrp2, nao or a robot YAML (feet mask)")
      ->capture_default_str();
  map_camera_cmd->add_option("--body-margin", map_camera.body_margin, "Feet mask margin [m]")
      ->capture_default_str();
  map_camera_cmd->add_flag("!--no-feet-mask", map_camera.body_mask,
                           "Let the robot's own feet become obstacles");
  map_camera_cmd->add_option("--device", map_camera.device,
                             "Vulkan device: index or name substring");
  map_camera_cmd->add_option("--out", map_camera.out, "Output folder")->capture_default_str();

  stepmap::apps::SegmentLearnOptions segment_learn;
  auto* segment_cmd = app.add_subcommand("segment", "Colour segmentation set-up");
  segment_cmd->require_subcommand(1);
  auto* learn_cmd = segment_cmd->add_subcommand("learn", "Colour thresholds from labelled samples");
  learn_cmd->add_option("--sample", segment_learn.samples, "IMAGE:MASK:NAME (repeatable)")
      ->required();
  learn_cmd->add_option("--trim", segment_learn.trim, "Outlier fraction dropped per channel end")
      ->capture_default_str();
  learn_cmd->add_option("--margin", segment_learn.margin, "Levels added around the kept range")
      ->capture_default_str();
  learn_cmd->add_option("--out", segment_learn.out, "Thresholds file")->capture_default_str();

  stepmap::apps::LocalizeOverheadOptions localize_overhead;
  auto* localize_cmd = app.add_subcommand("localize", "Localize the robot from fixed cameras");
  localize_cmd->require_subcommand(1);
  auto* localize_overhead_cmd = localize_cmd->add_subcommand(
      "overhead", "Head pose, feet and stance from an overhead image of the head markers");
  localize_overhead_cmd->add_option("--image", localize_overhead.image, "Overhead colour image")
      ->required();
  localize_overhead_cmd->add_option("--calib", localize_overhead.calib, "Camera calibration")
      ->required();
  localize_overhead_cmd->add_option("--floor", localize_overhead.floor,
                                    "Floor pose (stepmap calibrate floor; default: --calib's)");
  localize_overhead_cmd->add_option("--robot", localize_overhead.robot, "nao or a robot YAML")
      ->capture_default_str();
  localize_overhead_cmd->add_option("--robot-log", localize_overhead.robot_log,
                                    "robot.csv with the legs' encoder angles");
  localize_overhead_cmd->add_option("--time", localize_overhead.time,
                                    "The image's time on robot.csv's clock [s]");
  localize_overhead_cmd->add_option("--support", localize_overhead.support,
                                    "left|right (default: robot.csv's, else left)");
  localize_overhead_cmd->add_option("--correction", localize_overhead.correction,
                                    "Foot correction (stepmap eval overhead --correction-out)");
  localize_overhead_cmd->add_flag("--no-parallax", localize_overhead.no_parallax,
                                  "Take the markers at the floor (no eq. 5)");
  localize_overhead_cmd->add_option("--classes", localize_overhead.classes,
                                    "Colour classes 'target' and 'obstacle' (default: built in)");
  localize_overhead_cmd
      ->add_option("--target-height", localize_overhead.target_height,
                   "Height of the target's blob centre [m]")
      ->capture_default_str();
  localize_overhead_cmd->add_option("--depth", localize_overhead.depth,
                                    "Overhead depth image (16-bit PNG)");
  localize_overhead_cmd->add_option("--depth-calib", localize_overhead.depth_calib,
                                    "The depth camera's calibration with its floor pose");
  localize_overhead_cmd
      ->add_option("--grid", localize_overhead.grid, "Obstacle map grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  localize_overhead_cmd
      ->add_option("--obstacle-height", localize_overhead.obstacle_height,
                   "Cells whose top is higher are obstacles [m]")
      ->capture_default_str();
  localize_overhead_cmd->add_option("--map-out", localize_overhead.map_out,
                                    "Write the obstacle map (map_server YAML + PGM)");

  stepmap::apps::EvalOverheadOptions eval_overhead;
  auto* eval_cmd = app.add_subcommand("eval", "Evaluations in simulation against the truth");
  eval_cmd->require_subcommand(1);
  auto* eval_overhead_cmd = eval_cmd->add_subcommand(
      "overhead", "Paper 001's footstep localization trials: errors with and without corrections");
  eval_overhead_cmd->add_option("--trials", eval_overhead.trials, "Trials per support foot")
      ->capture_default_str();
  eval_overhead_cmd->add_option("--seed", eval_overhead.seed, "First evaluated seed")
      ->capture_default_str();
  eval_overhead_cmd
      ->add_option("--calibration-seed", eval_overhead.calibration_seed,
                   "First seed of the compliance correction's trials")
      ->capture_default_str();
  eval_overhead_cmd->add_flag("--true-calibration", eval_overhead.true_calibration,
                              "Use the simulator's camera instead of calibrating it");
  eval_overhead_cmd->add_option("--json", eval_overhead.json, "Write every trial and the table");
  eval_overhead_cmd->add_option("--correction-out", eval_overhead.correction_out,
                                "Write the calibrated foot correction");

  stepmap::apps::RunOverheadOptions run_overhead;
  auto* run_cmd = app.add_subcommand("run", "Closed-loop runs in simulation");
  run_cmd->require_subcommand(1);
  auto* run_overhead_cmd = run_cmd->add_subcommand(
      "overhead", "Paper 001's NAO walking to a moving ball, localized from the ceiling camera");
  run_overhead_cmd->add_option("--seed", run_overhead.seed, "Noise seed")->capture_default_str();
  run_overhead_cmd->add_option("--max-steps", run_overhead.max_steps, "Give up after")
      ->capture_default_str();
  run_overhead_cmd->add_option("--epsilon", run_overhead.epsilon, "Planner heuristic weight")
      ->capture_default_str();
  run_overhead_cmd->add_option("--margin", run_overhead.margin, "Obstacle safety margin [m]")
      ->capture_default_str();
  run_overhead_cmd->add_flag("--true-calibration", run_overhead.true_calibration,
                             "Use the simulator's camera instead of calibrating it");
  run_overhead_cmd->add_option("--expansions", run_overhead.expansions,
                               "Plan with this many expansions per replan instead of the "
                               "deadline (reproducible runs)");
  run_overhead_cmd->add_option("--out", run_overhead.out, "Output folder")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  if (run_overhead_cmd->parsed()) return stepmap::apps::run_overhead(run_overhead);
  if (localize_overhead_cmd->parsed())
    return stepmap::apps::run_localize_overhead(localize_overhead);
  if (eval_overhead_cmd->parsed()) return stepmap::apps::run_eval_overhead(eval_overhead);
  if (map_camera_cmd->parsed()) return stepmap::apps::run_map_camera(map_camera);
  if (learn_cmd->parsed()) return stepmap::apps::run_segment_learn(segment_learn);
  if (map_depth_cmd->parsed()) return stepmap::apps::run_map_depth(map_depth);
  if (sim_cmd->parsed()) {
    auto summary = stepmap::sim::write_simulation(sim);
    if (!summary) {
      spdlog::error("{}", summary.message());
      return 1;
    }
    std::printf("wrote %s: %.2f s, %u camera, %u ToF, %u depth frames, %zu mocap frames\n",
                sim.out.c_str(), summary->duration_s, summary->camera_frames, summary->tof_frames,
                summary->depth_frames, summary->mocap_frames);
    return 0;
  }
  if (camera_cmd->parsed()) return stepmap::apps::run_calibrate_camera(camera);
  if (floor_cmd->parsed()) return stepmap::apps::run_calibrate_floor(floor);
  if (extrinsics_cmd->parsed()) return stepmap::apps::run_calibrate_extrinsics(extrinsics);
  if (mounting_cmd->parsed()) return stepmap::apps::run_calibrate_mounting(mounting);
  if (tof_cmd->parsed()) return stepmap::apps::run_calibrate_tof(tof);
  if (info_cmd->parsed()) return stepmap::apps::run_mocap_info(mocap_in);
  if (convert_cmd->parsed()) return stepmap::apps::run_mocap_convert(mocap_in, mocap_out);
  if (plan_cmd->parsed()) return stepmap::apps::run_plan(plan);
  if (devices->parsed()) return stepmap::apps::run_devices(json);
  if (warp_cmd->parsed()) return stepmap::apps::run_warp_demo(warp_demo);
  if (demo_cmd->parsed()) return stepmap::apps::run_demo(demo);
  return 1;
}
