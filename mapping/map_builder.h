#pragma once
// The maps a robot builds online from its sensors, and the one way every command, benchmark and
// user program builds them: the floor mosaic and the occupancy grid from colour cameras (the
// ground-plane warp and colour segmentation of paper 000), the height map from range sensors (ToF
// or Z-depth). A MapBuilder is made once with every sensor's settings; each update() takes one
// frame of any of them.
//
// Guarantees:
//  - Two backends with one meaning: `vulkan` records all of a frame's kernels into one command
//    buffer and one submit, the maps staying on the device; `reference` runs the scalar oracles
//    of reference/ on the host.
//  - update() applies a whole frame or none of it: on an error every map is bit-identical to
//    what it was, and the error names the sensor and what was wrong.
//  - Only what a MapRequest names comes back from the device; the outputs are as of the last
//    update or fetch that asked for them.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/runtime/frame_stats.h"

namespace stepmap::vk {
class Context;
}

namespace stepmap::mapping {

// The most boxes a frame's robot body may have (the kernels' limit, kernels::kMaxBodyBoxes).
inline constexpr std::size_t kMaxBodyBoxes = 32;

// A colour camera that sees the floor.
struct CameraSensor {
  CameraModel camera{};
  // The robot's own boxes, grown by this, hide the floor behind them: those cells keep what the
  // mosaic held.
  float body_margin = 0.03f;
};

// A range sensor: a ToF camera (ranges along each ray) or a Z-depth camera.
struct RangeSensor {
  CameraModel camera{};
  bool radial = false;         // ToF ranges, else Z-depth
  std::vector<float> offsets;  // per-pixel range offsets (the ToF's offset mask); empty: none
  float near = 0.3f, far = 7.5f;
  PointFilters filters{};  // flying pixels, steep surfaces, the robot's own body
};

struct MapSettings {
  GridSpec grid{};            // the mosaic's and the height map's
  GridSpec occupancy_grid{};  // the occupancy grid's; width 0: the same as `grid`
  std::vector<ColourClass> classes;
  std::vector<CameraSensor> cameras;
  std::vector<RangeSensor> ranges;
  std::uint32_t open_x = 3, open_y = 3;  // the opening of the obstacle mask [cells]
  bool cumulative = false;               // a cell keeps its highest height, else the newest frame's
  // The median filter of the heights that come back: radius 1 (3x3) or 2 (5x5), an unknown cell
  // filled from at least median_min_known known neighbours; radius 0: the merged map itself
  // (median_min_known ignored). The merged map on the device stays unfiltered.
  std::uint32_t median_radius = 1, median_min_known = 5;
  std::string device;  // Vulkan device selector (runtime/context.h)
  bool validate = false;
};

// One sensor's data in a frame; `sensor` indexes MapSettings::cameras or ::ranges.
struct CameraInput {
  std::uint32_t sensor = 0;
  ImageRGB8View image;
  Pose T_world_sensor = Pose::Identity();
};
struct RangeInput {
  std::uint32_t sensor = 0;
  std::span<const float> metres;  // width x height, row-major; 0 or NaN: no return
  Pose T_world_sensor = Pose::Identity();
};

// A frame's range sensors merge into the height map in the order given: where two see one cell
// and the map keeps the newest height (not `cumulative`), the later one's stays.
struct MapFrame {
  std::uint32_t index = 0;        // stamps the last-seen layers; not kNeverSeen
  std::span<const BodyBox> body;  // the robot's own boxes, as the robot knows them
  std::span<const CameraInput> images;
  std::span<const RangeInput> ranges;
};

// What comes back to the host. On the vulkan backend occupancy, obstacles and segments share
// downloads: any of them brings back the packed mask and the occupancy grid.
struct MapRequest {
  bool occupancy = false;  // the occupancy grid
  bool obstacles = false;  // the opened obstacle mask, packed
  bool segments = false;   // the segment layer
  bool heights = false;    // the height map, median-filtered as the settings say
  bool mosaic = false;     // the floor mosaic
  bool points = false;     // each range sensor's world points of this frame (update only)
};

// The maps on the host, each as of the last update or fetch that asked for it.
struct MapOutputs {
  OccupancyGrid occupancy;  // on the occupancy grid
  // The opened obstacle mask on `grid`, packed 32 cells a word as label_packed_runs takes it
  // (core/blobs.h); obstacle_cells unpacks it.
  std::vector<std::uint32_t> obstacle_words;
  std::vector<std::uint32_t> segments;  // STEPMAP_SEGMENT_* (shaders/layouts/camera_path.h) a cell
  HeightMap heights;
  FloorMosaic mosaic;
  // Per range sensor: x, y, z and 1 per pixel, or all 0 where a pixel gave no point; empty for a
  // sensor the last update's frame did not have.
  std::vector<std::vector<std::array<float, 4>>> points;
};

// What the frames moved, summed over every update() (the set-up and fetch() apart).
struct MapTraffic {
  std::uint64_t bytes_up = 0, bytes_down = 0;
};

class MapBuilder {
 public:
  virtual ~MapBuilder() = default;

  // Takes one frame into the maps and brings back what `want` names.
  virtual Status update(const MapFrame& frame, const MapRequest& want = {}) = 0;
  // Brings back what `want` names without a frame (`points` is ignored).
  virtual Status fetch(const MapRequest& want) = 0;

  const MapOutputs& outputs() const { return out_; }
  const MapSettings& settings() const { return settings_; }
  virtual std::string label() const = 0;
  virtual MapTraffic traffic() const { return {}; }
  // The last submit's timings and bytes (the vulkan backend; empty for the reference).
  virtual const vk::FrameStats& last_frame() const { return no_stats_; }
  virtual std::uint64_t validation_errors() const { return 0; }
  // The device failed (a submit or a wait): the maps are no longer known, and every update and
  // fetch fails from now on. A refused frame is not a failure.
  virtual bool device_lost() const { return false; }

 protected:
  explicit MapBuilder(MapSettings settings);
  // Refuses a frame whose sensors are not in the settings or whose images have the wrong size,
  // naming the input.
  Status check_shapes(const MapFrame& frame) const;

  MapSettings settings_;
  MapOutputs out_;

 private:
  vk::FrameStats no_stats_{};
};

// Checks the settings (grids, sensors, classes, median) and makes the backend: "vulkan" (on its
// own context, from settings.device and settings.validate) or "reference". Errors name what
// failed: a setting, no Vulkan device, a kernel.
Result<std::unique_ptr<MapBuilder>> create_map_builder(const std::string& backend,
                                                       const MapSettings& settings);
// The vulkan backend on a context the caller owns and keeps alive as long as the builder; the
// settings' device and validate are the context's, not read here.
Result<std::unique_ptr<MapBuilder>> create_vulkan_map_builder(const vk::Context& ctx,
                                                              const MapSettings& settings);
// The vulkan backend on a context of its own.
Result<std::unique_ptr<MapBuilder>> create_owned_vulkan_map_builder(const MapSettings& settings);
Result<std::unique_ptr<MapBuilder>> create_reference_map_builder(const MapSettings& settings);

// The packed obstacle mask as 0 or 1 a cell of `grid`, row-major.
std::vector<std::uint32_t> obstacle_cells(std::span<const std::uint32_t> words,
                                          const GridSpec& grid);

// Checks settings as create_map_builder does, with the occupancy grid filled in.
Result<MapSettings> checked_settings(const MapSettings& settings);

}  // namespace stepmap::mapping
