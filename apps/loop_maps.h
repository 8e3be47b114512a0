#pragma once
// The maps of the closed loop (`stepmap demo`), from one frame of the head camera and the depth
// sensor: the floor mosaic, the camera's occupancy grid and the median-filtered height map. Two
// backends with one meaning: `vulkan` records both paths into one command buffer and one submit
// per frame, the maps staying on the device; `reference` runs the scalar oracles of reference/
// on the CPU, for comparing a whole run against the kernels.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "core/camera.h"
#include "core/colour_classes.h"
#include "core/depth_image.h"
#include "core/floor_mosaic.h"
#include "core/grid_spec.h"
#include "core/height_map.h"
#include "core/image.h"
#include "core/occupancy_grid.h"
#include "core/pose.h"
#include "core/result.h"
#include "core/robot_body.h"

namespace stepmap::apps {

struct LoopMapSettings {
  GridSpec grid{};
  CameraModel camera{}, depth_camera{};
  std::vector<ColourClass> classes;
  float depth_near = 0.3f, depth_far = 3.0f;
  bool radial = false;               // ToF ranges (distance along the ray), else Z-depth
  std::vector<float> depth_offsets;  // the ToF's per-pixel offset mask (empty: none)
  float flying_jump = 0.0f;          // the flying-pixel filter's range jump (0: off)
  float body_margin = 0.03f;         // around the robot's own boxes, in both paths
  float steep_degrees = 70.0f;       // depth points on steeper surfaces are dropped
  std::uint32_t median_radius = 1, median_min_known = 5;  // 3x3, holes filled from 5 neighbours
  std::string device;                                     // Vulkan device selector
  bool validate = false;
};

struct LoopFrame {
  const ImageRGB8* image = nullptr;
  Pose T_world_camera = Pose::Identity();
  const DepthImage* depth = nullptr;
  Pose T_world_depth = Pose::Identity();
  std::span<const BodyBox> body;  // the robot's boxes as the robot knows them
  std::uint32_t index = 0;
  bool want_mosaic = false;  // bring the mosaic back too (for pictures)
};

class LoopMaps {
 public:
  virtual ~LoopMaps() = default;
  // Takes one frame into the maps; an error leaves them as they were.
  virtual Status update(const LoopFrame& frame) = 0;
  virtual const OccupancyGrid& occupancy() const = 0;
  virtual const HeightMap& heights() const = 0;  // median-filtered
  // The mosaic as of the last frame that asked for it (or fetched now where that is cheap).
  virtual Result<FloorMosaic> mosaic() = 0;
  virtual std::string label() const = 0;
  virtual std::uint64_t bytes_up() const { return 0; }    // host to device, all frames
  virtual std::uint64_t bytes_down() const { return 0; }  // device to host, all frames
  virtual std::uint64_t validation_errors() const { return 0; }
};

// `backend`: "vulkan" or "reference". Errors name what failed (no Vulkan device, a kernel).
Result<std::unique_ptr<LoopMaps>> create_loop_maps(const std::string& backend,
                                                   const LoopMapSettings& settings);

}  // namespace stepmap::apps
