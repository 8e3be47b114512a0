#pragma once
#include <cstdint>
#include <string>

namespace stepmap::apps {

struct DemoOptions {
  std::string scene = "lab-dynamic";
  std::string robot = "hrp2";
  std::uint64_t seed = 1;
  std::uint32_t steps = 60;  // at most this many steps
  std::string grid = "-2,-2,4,4,0.02";
  std::string device;
  std::string backend = "vulkan";  // or "reference": the scalar oracles on the CPU
  // The range sensor: "tof" (paper 000's SwissRanger-like time-of-flight camera, radial ranges,
  // its offset mask calibrated at set-up on a wall) or "depth" (a Kinect-like Z-depth camera).
  std::string range_sensor = "depth";
  bool validate = false;
  bool video = true;
  double epsilon = 1.5;
  // > 0: plan with this budget of expansions per replan instead of the step cycle's wall-clock
  // deadline, so that a run is the same on any machine (the tests use it).
  std::size_t expansions = 0;
  std::uint32_t keep_frames = 0;  // write the maps of the first N frames to out/frames/
  std::string out = "stepmap-demo";
  bool quiet = false;  // no progress bar and no summary on stdout (the benchmark)
};

// `stepmap demo`, the main job: paper 000's closed loop in simulation. The HRP-2
// walks from its start to the mocap-tracked goal in a room whose obstacles move. At every stance
// change the simulator renders the head camera and the depth sensor. Mocap gives the head's pose (a
// marker fit) and the encoders the legs' angles. The camera path (warp into the floor mosaic,
// segmentation, opening, occupancy) and the depth path (points, scatter-max, merge) update the maps
// on Vulkan in one submit. The planner replans on both maps from the stance the robot knows,
// reusing the previous plan, and the robot executes the next step with a small error. An
// experimenter puts a box onto the current path. Writes keyframes, a video, the maps, the footstep
// log and a report; only the report reads the simulator's truth.
int run_demo(const DemoOptions& options);

}  // namespace stepmap::apps
