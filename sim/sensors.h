#pragma once
// Sensors ray-cast in a TracedScene, multi-threaded, in packets of 16, deterministic in their
// seed: a colour camera (pinhole + OpenCV distortion, raw distorted image, Lambertian shading
// with one light, pixel noise), a Kinect/RealSense-style Z-depth camera (quantized, holes at
// depth edges), and a SwissRanger SR-2-style time-of-flight camera (radial distance, phase wrap,
// range-proportional noise, a fixed per-pixel offset pattern, mixed pixels at depth edges, an
// amplitude image, invalid pixels at low amplitude). And the ground truth a map is scored
// against: height and floor occupancy for any GridSpec.
#include <cstdint>
#include <vector>

#include "stepmap/core/camera.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/sim/tracer.h"

namespace stepmap::sim {

// Per (sub-)pixel normalised undistorted ray directions (x, y, 1) of a camera, computed once.
struct CameraRays {
  CameraModel camera;
  int supersample = 1;                  // per axis
  std::vector<Eigen::Vector2f> normal;  // [(v * ss + sy) * (width * ss) + u * ss + sx]
};
CameraRays make_camera_rays(const CameraModel& camera, int supersample = 1);

struct ColourOptions {
  double noise_sigma = 2.0;  // grey levels
  std::uint64_t seed = 1;
  std::uint64_t frame = 0;
};
ImageRGB8 render_colour(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                        const ColourOptions& options = {});

struct DepthOptions {
  double counts_per_metre = 1000;  // the 16-bit file's depth scale; depths are quantized to it
  double min_range = 0.3, max_range = 8.0;
  double edge_jump = 0.05;  // relative depth step to a neighbour that makes an edge
  double edge_hole_probability = 0.5;
  std::uint64_t seed = 1;
  std::uint64_t frame = 0;
};
// Z-depth in metres (NaN = hole / out of range); needs 1 ray per pixel (supersample 1).
DepthImage render_z_depth(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                          const DepthOptions& options = {});

// The SR-2's 160 x 124 array (40 x 54 um pixels behind an 8 mm lens).
CameraModel swissranger_sr2();

// Paper 001's ceiling Kinect colour camera (640 x 480, 525 px focal length) and its pose over a
// scene: optical axis straight down, image x along the camera's yaw.
CameraModel overhead_camera_model();
Pose overhead_camera_pose(const OverheadCamera& camera);
// The Kinect's depth (IR) camera beside its colour camera: 2.5 cm along image x.
Pose overhead_depth_pose(const Pose& T_world_colour);

// The HRP-2's head camera: 640 x 480 with strong barrel distortion, as paper 000's.
CameraModel head_camera_model();

// A Kinect-like 640 x 480 depth camera (58 degrees across), or a RealSense-like 1280 x 720 one
// (87 degrees across).
CameraModel depth_camera_model(bool hd = false);

struct TofOptions {
  double wrap_range = 7.5;         // m: ranges beyond wrap around (phase ambiguity)
  double noise_per_metre = 0.004;  // sigma = 4 mm per metre of range
  double offset_amplitude = 0.02;  // the fixed pattern: about +-2 cm
  double mixed_threshold = 0.05;   // m: sub-ray spread that makes a mixed pixel
  double amplitude_at_1m = 20000;  // amplitude of a reflectivity-1 surface facing the sensor at 1 m
  double min_amplitude = 150;      // below: invalid (NaN)
  std::uint64_t pattern_seed = 7;  // the sensor's own offset pattern (fixed across frames)
  std::uint64_t seed = 1;
  std::uint64_t frame = 0;
};

struct TofFrame {
  DepthImage range;  // radial distance [m], NaN = invalid
  std::vector<std::uint16_t> amplitude;
  // Truth: the noise-free radial range (mixed pixels: the nearest surface), the injected
  // offsets, and which pixels are mixed.
  DepthImage true_range;
  std::vector<float> offsets;
  std::vector<std::uint8_t> mixed;
};
// `rays` must use supersample 2 (the four sub-rays of a pixel blend at edges).
TofFrame render_tof(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                    const TofOptions& options = {});

// The fixed per-pixel offset pattern of a ToF sensor [m].
std::vector<float> tof_offset_pattern(const CameraModel& camera, const TofOptions& options);

// Height truth: the highest geometry over each cell, by vertical rays on a supersample^2 grid
// in the cell (floor = 0).
HeightMap truth_height_map(const TracedScene& scene, const GridSpec& grid, int supersample = 3);

// Floor occupancy truth in two layers (1 = set): cells a flat coloured patch covers for the most
// part (more than half of the supersample^2 vertical rays: how a map image of the floor samples
// it, so a patch's boundary is unbiased), and cells a solid object covers seen from above (any of
// the rays: the conservative layer the camera path's scoring keeps its distance from).
struct FloorTruth {
  GridSpec grid;
  std::vector<std::uint8_t> patch;
  std::vector<std::uint8_t> solid;
};
FloorTruth truth_floor(const TracedScene& scene, const GridSpec& grid, int supersample = 3);

// Floor cells a camera frame saw: 1 where at least one pixel's ray reaches the floor or a flat
// patch on it (not a solid object, not the robot) inside the cell. Row j = 0 is the lowest y.
std::vector<std::uint8_t> seen_floor_cells(const TracedScene& scene, const CameraRays& rays,
                                           const Pose& T_world_cam, const GridSpec& grid);

// Cells whose top a depth sensor's frame saw: 1 where at least one ray within `max_range` hits
// a surface of the scene (not the robot) in the cell no more than `tolerance` below the cell's
// top in `top` (the truth height map on `grid`). A cell of which only the floor beside a box, or
// the box's side, was in view is not seen: its maximum height was not measurable. The depth
// path's accuracy is scored over the union of these footprints. Row j = 0 is the lowest y.
std::vector<std::uint8_t> seen_top_cells(const TracedScene& scene, const CameraRays& rays,
                                         const Pose& T_world_cam, const HeightMap& top,
                                         double max_range, double tolerance = 0.01);

// Pixels of a frame that see the robot itself: 1 where at least one of the pixel's rays first
// hits the robot's body or its markers. Row-major from the top image row. The body filter of the
// depth path is scored against this.
std::vector<std::uint8_t> robot_pixels(const TracedScene& scene, const CameraRays& rays,
                                       const Pose& T_world_cam);
// Pixels whose rays all first hit scene object `object` (an index into the scene's objects):
// the labelled samples colour classes are learnt from.
std::vector<std::uint8_t> object_pixels(const TracedScene& scene, const CameraRays& rays,
                                        const Pose& T_world_cam, int object);

// A deterministic standard normal from (seed, stream, index): the same on any thread count.
double hashed_gaussian(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);
double hashed_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);

}  // namespace stepmap::sim
