#pragma once
// Scalar oracle of shaders/segment_floor.comp: the floor mosaic's colours to the segment layer
// (unseen, floor, or a colour class; the values of shaders/layouts/camera_path.h).
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/colour_classes.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/shaders/layouts/camera_path.h"

namespace stepmap::reference {

inline constexpr std::uint32_t kSegmentUnseen = STEPMAP_SEGMENT_UNSEEN;
inline constexpr std::uint32_t kSegmentFloor = STEPMAP_SEGMENT_FLOOR;
inline constexpr std::uint32_t kSegmentClass0 = STEPMAP_SEGMENT_CLASS0;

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

}  // namespace stepmap::reference
