#pragma once
// The per-pixel ray table of a depth sensor, shared by the depth kernel and its reference: pixel
// (u, v)'s undistorted direction in the camera frame, scaled so that the measurement times the
// ray is the point. Radial-distance sensors (ToF) measure along the ray: unit rays. Z-depth
// sensors (Kinect, RealSense) measure along the optical axis: rays with z = 1.
#include <array>
#include <cstdint>
#include <vector>

#include "stepmap/core/camera.h"

namespace stepmap {

enum class DepthKind : std::uint8_t { kRadial, kZ };

// width * height entries of (x, y, z, 1), row-major from the top row; (0, 0, 0, 0) for a pixel
// with no ray (beyond the distortion's fold radius).
std::vector<std::array<float, 4>> depth_ray_table(const CameraModel& camera, DepthKind kind);

// The per-pixel filters of the depth path's point stage (shaders/depth_points.comp and its
// reference), both off by default.
struct PointFilters {
  // > 0: drop flying pixels, which jump by more than this fraction of their range from both
  // neighbours on one image axis and lie between them.
  float flying_jump = 0.0f;
  // > 0: drop points on surfaces steeper than acos(steep_cos) from horizontal (walls, box sides,
  // risers), whose heights are only lower bounds of their cells' tops.
  float steep_cos = 0.0f;
  // The body filter's margin: each of the robot's boxes grows by this on every side, for the
  // errors of the encoders, the chain and the head's pose [m].
  float body_margin = 0.03f;
};

// The ordered-uint encoding of a height for scatter-max, and its inverse: order-preserving
// over all non-NaN floats, -0 folded to +0; 0 is below every encoded value ("no point").
std::uint32_t ordered_height(float h);
float height_from_ordered(std::uint32_t u);

}  // namespace stepmap
