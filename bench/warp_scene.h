#pragma once
// The warp benchmarks' input: a 640x480 head camera with barrel distortion over the lab floor, and
// a square floor grid that it sees at least 90 % of (checked, not assumed).
#include <cstdint>

#include "core/camera.h"
#include "core/grid_spec.h"
#include "core/image.h"
#include "core/pose.h"

namespace stepmap::bench {

struct WarpScene {
  CameraModel camera;
  Pose T_world_cam;
  GridSpec grid;
  ImageRGB8 image;
  double coverage = 0.0;  // fraction of grid cells the reference writes
};

// `cells` per side; the grid's extent is fixed (it depends only on the view), so every size warps
// the same floor at a different resolution.
WarpScene make_warp_scene(std::uint32_t cells);

}  // namespace stepmap::bench
