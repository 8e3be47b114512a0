#pragma once
// Scalar oracles of the camera path's kernels, same meaning as shaders/segment_floor.comp,
// shaders/morph_mask.comp and shaders/occupancy_from_mask.comp: the floor mosaic's colours to
// the segment layer (unseen, floor, or colour class), the opening of the obstacle mask with a
// rectangular element, and the occupancy grid at any resolution.
#include <cstdint>
#include <span>
#include <vector>

#include "core/colour_classes.h"
#include "core/grid_spec.h"
#include "core/robot_body.h"

namespace stepmap::reference {

inline constexpr std::uint32_t kSegmentUnseen = 0, kSegmentFloor = 1, kSegmentClass0 = 2;

// `rgba` and `last_seen` are the mosaic's layers with rows of `pitch` cells; the result is
// grid.width x grid.height, row-major. Cells whose floor point lies under one of the robot's
// boxes (grown by `margin`, its x-y extent) are floor whatever their colour.
std::vector<std::uint32_t> segment_floor(std::span<const std::uint32_t> rgba,
                                         std::span<const std::uint32_t> last_seen,
                                         std::uint32_t pitch, const GridSpec& grid,
                                         std::span<const ColourClass> classes,
                                         std::span<const BodyBox> body = {}, double margin = 0);

// Whether the floor point (x, y) lies under a box grown by `margin` (its x-y extent, the local z
// left out); > 0 inside by that much, <= 0 outside.
double depth_under_body(double x, double y, std::span<const BodyBox> body, double margin);

// Opening (erode, then dilate) of the obstacle mask (segment >= class 0) with a kx x ky
// rectangle anchored at (kx / 2, ky / 2); cells outside the grid take no part. 0/1 per cell.
std::vector<std::uint32_t> open_obstacles(std::span<const std::uint32_t> segment,
                                          std::uint32_t width, std::uint32_t height,
                                          std::uint32_t kx, std::uint32_t ky);

// 100 occupied, 0 free, 255 unknown per cell of `coarse`, from the mask and segment on `fine`.
std::vector<std::uint32_t> occupancy_from_mask(std::span<const std::uint32_t> mask,
                                               std::span<const std::uint32_t> segment,
                                               const GridSpec& fine, const GridSpec& coarse);

}  // namespace stepmap::reference
