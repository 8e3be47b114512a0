#pragma once
// Scalar oracle of shaders/morph_mask.comp: the opening of the obstacle mask.
#include <cstdint>
#include <span>
#include <vector>

namespace stepmap::reference {

// Opening (erode, then dilate) of the obstacle mask (segment >= class 0) with a kx x ky
// rectangle anchored at (kx / 2, ky / 2); cells outside the grid take no part. 0/1 per cell.
std::vector<std::uint32_t> open_obstacles(std::span<const std::uint32_t> segment,
                                          std::uint32_t width, std::uint32_t height,
                                          std::uint32_t kx, std::uint32_t ky);

}  // namespace stepmap::reference
