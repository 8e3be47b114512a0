#pragma once
#include <string>

namespace stepmap::apps {

struct MapDepthOptions {
  std::string recording, sensor, grid = "-2,-2,4,4,0.01", out = "depth_map";
  double offset = 0.0;  // sensor-to-mocap clock offset [s]
  float near = 0.3f, far = 7.5f;
  bool cumulative = false;  // keep the maximum instead of the newest value per cell
  int median = 1;           // 0: none, 1: 3x3, 2: 5x5
  double flying_jump =
      -1;  // relative jump of the flying-pixel filter (-1: 0.03 for ToF, off for Z)
  // Points on surfaces steeper than this from horizontal are dropped (their heights are only
  // lower bounds of their cells' tops); 90 keeps every point.
  double max_slope_deg = 70;
  // The body filter: with robot.csv in the recording and the sensor on the head's mocap body,
  // the points on the robot's own body (this robot's boxes, grown by the margin) are dropped.
  std::string robot = "hrp2";
  double body_margin = 0.03;
  bool body_filter = true;
  std::string ply;  // world point cloud output (binary PLY); empty: DIR/points.ply, "-": none
  std::string device;
  // TUM RGB-D input instead of a recording: the dataset folder (depth.txt), the trajectory
  // (default DIR/groundtruth.txt), the depth camera's calibration and the PNGs' counts per metre.
  std::string tum, poses, calib;
  double depth_scale = 5000;
};

// `stepmap map depth`: a recording's depth sensor (ToF or Z-depth), localized by its mocap
// body, into a height map on the Vulkan device: per frame one submit of points, scatter-max and
// merge; the median at the end.
int run_map_depth(const MapDepthOptions& options);

}  // namespace stepmap::apps
