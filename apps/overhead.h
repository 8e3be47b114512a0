#pragma once
// Paper 001's overhead commands (`localize overhead`, `eval overhead`) and the pieces of its
// simulated installation that `run overhead` shares: the camera's set-up, the compliance
// correction, the obstacle map from the depth camera.
#include <cstdint>
#include <span>
#include <string>

#include "stepmap/base/result.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap::apps {

struct LocalizeOverheadOptions {
  std::string image, calib, floor, robot = "nao";
  std::string robot_log;   // robot.csv: the legs' encoder angles (else the standing posture)
  double time = -1;        // the image's time on robot.csv's clock (with robot_log)
  std::string support;     // left|right (default: robot.csv's support flag, else left)
  std::string correction;  // foot correction file (stepmap eval overhead --correction-out)
  bool no_parallax = false;
  // The world from above: the colour image's target and obstacle, and with a depth image its
  // obstacle map.
  std::string classes;             // colour classes "target" and "obstacle" (default: built in)
  double target_height = 0.05;     // the height the target's blob centre sees (a ball's radius)
  std::string depth, depth_calib;  // overhead depth image and its calibration (with floor pose)
  std::string grid = "-1,-1,2,2,0.02";
  double obstacle_height = 0.03;  // cells whose top is higher are obstacles
  std::string map_out;            // occupancy grid (map_server YAML + PGM)
};

// The obstacle map from the overhead depth camera (paper 001's Kinect): its points (the depth
// path's reference, flying pixels and the localized robot's body removed) scatter-maxed into
// `grid`; a cell whose top is above `min_height` is occupied, a cell with points below free, a
// cell without points unknown, unless the robot's own body is what hides it from the camera
// (the floor it stands on and its shadow): free.
Result<OccupancyGrid> overhead_obstacle_map(const DepthImage& depth,
                                            const CameraCalibration& calibration,
                                            const GridSpec& grid, std::span<const BodyBox> body,
                                            double min_height);

// The overhead camera as a session sets it up: by Zhang's calibration from 12 rendered views of
// paper 001's board (50 mm squares) held 1.3 .. 2.3 m below it at varied tilts, then its floor
// pose from four frames of the board lying on the floor under it, which is what `stepmap
// calibrate camera` and `calibrate floor` do with real images; or, with `use_truth`, the
// simulator's own camera.
Result<localize::OverheadCamera> set_up_overhead_camera(const CameraModel& truth_camera,
                                                        const Pose& truth_T_world_cam,
                                                        bool use_truth);

// The compliance correction from `trials` simulated transitions per support foot (seeds
// first_seed ..), localized through `camera` and compared with their truth: the calibration
// session a real robot would go through with mocap on its feet.
Result<localize::FootCorrection> calibrate_compliance(
    const sim::Scene& scene, const RobotModel& robot, const localize::OverheadCamera& camera,
    const sim::CameraRays& rays, const Pose& truth_T_world_cam, std::uint64_t first_seed,
    std::uint32_t trials);

// `stepmap localize overhead`: the head pose, both feet and the stance from one overhead image,
// as JSON on stdout.
int run_localize_overhead(const LocalizeOverheadOptions& options);

struct EvalOverheadOptions {
  std::uint32_t trials = 15;              // per support foot
  std::uint64_t seed = 1;                 // evaluation seeds seed .. seed + 2 trials - 1
  std::uint64_t calibration_seed = 1001;  // the compliance correction's trials (disjoint)
  bool true_calibration = false;          // skip Zhang + floor pose; use the simulator's camera
  std::string json;                       // write every trial and the table here
  std::string correction_out;             // write the calibrated foot correction here
};

// `stepmap eval overhead`: paper 001's evaluation in simulation. Calibrates the overhead camera
// from rendered boards (Zhang, then the floor pose), calibrates the compliance correction on
// trials of other seeds, then localizes the feet on `trials` frames per support foot and prints
// mean +- standard deviation of the errors against the truth, with and without each correction.
int run_eval_overhead(const EvalOverheadOptions& options);

}  // namespace stepmap::apps
