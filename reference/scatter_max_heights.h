#pragma once
// Scalar oracle of shaders/scatter_max_heights.comp (and of the scatter fused into
// shaders/depth_points.comp): world points to a per-frame height grid.
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/grid_spec.h"
#include "stepmap/reference/depth_points.h"

namespace stepmap::reference {

// Heights (ordered-uint, 0 = no point) and counts per cell; the cell of a point is computed in
// float exactly as the shader does, so both agree bit for bit on the same points.
void scatter_max_heights(std::span<const Point4> points, const GridSpec& grid,
                         std::vector<std::uint32_t>& heights, std::vector<std::uint32_t>& counts);

}  // namespace stepmap::reference
