#pragma once
// A flat floor with coloured planar patches (paper 000's coloured floor obstacles), rendered
// analytically through a distorted camera: ground-truth images for the warp path that need no ray
// caster. Colour is known exactly at every floor point, so a warp can be scored against truth.
#include <array>
#include <cstdint>
#include <vector>

#include "stepmap/core/camera.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::sim {

using Rgb = std::array<std::uint8_t, 3>;

// A rectangle on the floor: centre, size along its own axes, heading (radians about +z).
struct FloorPatch {
  double cx = 0, cy = 0, length = 0, width = 0, yaw = 0;
  Rgb colour{};
};

struct FloorScene {
  double tile = 0.5;                                 // checker tile edge [m]
  Rgb tile_a{200, 200, 190}, tile_b{160, 160, 150};  // floor checker colours
  Rgb sky{40, 60, 90};                               // what rays that miss the floor see
  std::vector<FloorPatch> patches;                   // later patches cover earlier ones
};

// The 4 m x 4 m lab floor of paper 000 (origin at its centre) with patches of several colours.
FloorScene lab_floor_scene();

// Floor colour at (X, Y, 0).
Rgb floor_colour(const FloorScene& scene, double X, double Y);

// Distance from (X, Y) to the nearest colour edge (patch outline or tile boundary) [m].
double distance_to_colour_edge(const FloorScene& scene, double X, double Y);

// Renders the raw (distorted) image a camera at T_world_cam sees: each pixel is undistorted to
// its ray, the ray meets the floor, the colour there is averaged over `supersample`^2 sub-pixels.
ImageRGB8 render_floor_view(const FloorScene& scene, const CameraModel& camera,
                            const Pose& T_world_cam, int supersample = 2);

}  // namespace stepmap::sim
