#pragma once
// The warp demo's world: the wide-angle head camera, the path it is carried along over the lab
// floor, and the mosaic's score against the floor's true colours. Deterministic: a frame index
// gives the same pose on every run and every backend, so the backends warp the same images.
#include <cstddef>
#include <cstdint>

#include "stepmap/core/camera.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/pose.h"
#include "stepmap/sim/floor_scene.h"

namespace stepmap::apps {

// A wide-angle head camera with visible barrel distortion, as on the HRP-2's head.
CameraModel warp_demo_camera();

// The head camera of a robot walking from (-1.4, -1.3) to (1.3, 1.2): 1.45 m high with a few
// centimetres of lateral sway and vertical bob at the step frequency, looking 1.3 m ahead.
// `frame` runs 0 .. frames - 1 from the start to the goal.
Pose warp_demo_pose(std::uint32_t frame, std::uint32_t frames);

struct WarpDemoScore {
  std::size_t compared = 0;  // seen cells at least 2 cm from any colour edge
  std::size_t matching = 0;  // of those, the cells within 12 of the true colour in every channel
};

// Seen cells at least 2 cm from any colour edge must show the floor's true colour.
WarpDemoScore score_warp_mosaic(const FloorMosaic& mosaic, const sim::FloorScene& scene);

}  // namespace stepmap::apps
