#pragma once
// `stepmap map camera` and `stepmap segment learn`: the camera path over a recording, and the
// colour classes it segments by.
#include <cstdint>
#include <string>
#include <vector>

namespace stepmap::apps {

struct MapCameraOptions {
  std::string recording, sensor, grid = "-2,-2,4,4,0.01", out = "camera_map";
  std::string classes;  // the colour classes' thresholds (stepmap segment learn)
  // The sensor-to-mocap clock offset: seconds, or "auto" (estimated from the frames themselves
  // over 0 +- time_offset_range).
  std::string time_offset = "0";
  double time_offset_range = 0.1;  // [s]
  // A height map (stepmap map depth) of the same room: auto leaves out the floor within 5 cm of
  // its cells above 2 cm (boxes, steps), which break the floor-plane assumption.
  std::string height_map;
  double occupancy_resolution = 0;  // 0: the mosaic's
  std::uint32_t open = 3;           // the opening's square element [cells]
  std::string robot = "hrp2";       // the robot whose feet are masked (robot.csv + head pose)
  double body_margin = 0.03;
  bool body_mask = true;
  std::string device;
};

// `stepmap map camera`: a recording's head camera, localized by its mocap body, into the floor
// mosaic, the obstacle mask, the blobs and the occupancy grid on the Vulkan device, one submit
// per frame (warp, segmentation, opening, occupancy); labelling on the CPU at the end.
int run_map_camera(const MapCameraOptions& options);

struct SegmentLearnOptions {
  std::vector<std::string> samples;  // IMAGE:MASK:NAME (mask: non-zero pixels are the class)
  std::string out = "classes.yaml";
  double trim = 0.005;
  int margin = 3;
};

// `stepmap segment learn`: colour classes from labelled sample images.
int run_segment_learn(const SegmentLearnOptions& options);

}  // namespace stepmap::apps
