#pragma once
// Scalar oracle of shaders/occupancy_from_mask.comp: the occupancy grid at any resolution from
// the opened obstacle mask and the segment layer.
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/grid_spec.h"

namespace stepmap::reference {

// 100 occupied, 0 free, 255 unknown per cell of `coarse`, from the mask and segment on `fine`.
std::vector<std::uint32_t> occupancy_from_mask(std::span<const std::uint32_t> mask,
                                               std::span<const std::uint32_t> segment,
                                               const GridSpec& fine, const GridSpec& coarse);

}  // namespace stepmap::reference
