#pragma once
// `stepmap sim`: runs a scene with a walking robot and writes a recording in DESIGN.md's layout
// (sensors.yaml, bodies.yaml, mocap.trc, per-sensor frames and frames.csv, robot.csv,
// calibration files) with its truth/ (exact sensor and foot poses as TUM trajectories, the
// height map and the two floor-occupancy layers, the object list, the clocks, the ToF's injected
// offsets and mixed-pixel masks). The same seed gives the same bytes.
#include <cstdint>
#include <string>

#include "stepmap/base/result.h"

namespace stepmap::sim {

struct SimulationOptions {
  std::string scene = "lab";  // embedded name or YAML file
  std::string robot;          // preset or robot YAML ("": nao for overhead scenes, else hrp2)
  std::uint32_t frames = 10;  // camera frames (15 Hz); 0: the whole walk
  double duration_s = 0;      // overrides frames when > 0
  std::uint64_t seed = 1;
  std::string out;
  double truth_resolution = 0.01;      // truth maps' cell size [m]
  std::string depth_size = "640x480";  // or 1280x720 (Kinect / RealSense shapes)
};

struct SimulationSummary {
  std::uint32_t camera_frames = 0, tof_frames = 0, depth_frames = 0;
  std::size_t mocap_frames = 0;
  double duration_s = 0;
};

Result<SimulationSummary> write_simulation(const SimulationOptions& options);

}  // namespace stepmap::sim
