#pragma once
// Scalar oracle of shaders/depth_points.comp: range pixels to world points (validity, offset
// correction, backprojection through the ray table, T_world_cam, the flying-pixel, steep-surface
// and body filters). The scatter-max of the points is reference/scatter_max_heights.h.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/depth_rays.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"

namespace stepmap::reference {

using Point4 = std::array<float, 4>;  // x, y, z, valid (1) or 0 with all zero

// Points in double precision (the kernel's float results are within the conformance test's
// stated tolerance of these). `offsets` empty: no offset mask.
// `filters` drop flying pixels and points on steep surfaces (see shaders/depth_points.comp);
// `width` is the image's.
void depth_points(std::span<const float> depth, std::span<const std::array<float, 4>> rays,
                  std::span<const float> offsets, const Pose& T_world_cam, float near, float far,
                  std::vector<Point4>& points, const PointFilters& filters = {},
                  std::uint32_t width = 0, std::span<const BodyBox> body = {});

// How far a world point lies inside the robot's body: the largest, over the boxes grown by
// `margin`, of the smallest distance to a face from inside (> 0: on the body; <= 0: off it).
double depth_inside_body(const Eigen::Vector3d& p, std::span<const BodyBox> body, double margin);

// Per pixel, |n_z| / |n| of the surface normal in the world from the two image-axis tangents
// (each toward the neighbour with the smaller range step), in double; NaN where the slope is
// unknown (a tangent missing, or the pixel itself unusable). A point is steep when this is below
// PointFilters::steep_cos.
std::vector<double> surface_normal_z(std::span<const float> depth,
                                     std::span<const std::array<float, 4>> rays,
                                     std::span<const float> offsets, const Pose& T_world_cam,
                                     float near, float far, std::uint32_t width);

// Which pixels the flying-pixel rule drops (1), on offset-corrected ranges.
std::vector<std::uint8_t> flying_pixels(std::span<const float> depth,
                                        std::span<const float> offsets, std::uint32_t width,
                                        float jump);

}  // namespace stepmap::reference
