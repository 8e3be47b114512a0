#pragma once
// Scalar oracle of shaders/median_heights.comp: the unknown-aware median filter of the heights
// (3x3 or 5x5; holes filled when enough neighbours are known).
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/grid_spec.h"

namespace stepmap::reference {

// radius 1 (3x3) or 2 (5x5); an unknown cell is filled when >= min_known neighbours are known.
void median_heights(std::span<const float> source, const GridSpec& grid, std::uint32_t radius,
                    std::uint32_t min_known, std::vector<float>& target);

}  // namespace stepmap::reference
