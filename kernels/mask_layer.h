#pragma once
// What the camera path's mask kernels (segment_floor, morph_mask, occupancy_from_mask) share: the
// obstacle mask and the seen bits on the device, packed 32 cells a word (bit b of word w of row y
// is cell (32 w + b, y), (width + 31) / 32 words a row, as core/blobs.h's label_packed_runs
// reads it), and the workgroup the three dispatch over mask words.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/grid_spec.h"

namespace stepmap::kernels {

// 16 x 4 mask words per workgroup: 64 invocations, 8 llvmpipe lanes x 8 (any GPU's warp divides
// it).
inline constexpr std::uint32_t kMaskGroupX = 16, kMaskGroupY = 4;

inline std::uint32_t mask_words_per_row(std::uint32_t width) {
  return (width + 31) / 32;
}

inline std::uint32_t group_count(std::uint32_t n, std::uint32_t per) {
  return std::max(1u, (n + per - 1) / per);
}

// A mask of one word a cell (0 or not) of `grid`, packed.
std::vector<std::uint32_t> pack_mask(std::span<const std::uint32_t> cells, const GridSpec& grid);

// A packed mask as 0 or 1 a cell of `grid`, row-major; all 0 when `words` is too short.
std::vector<std::uint32_t> unpack_mask(std::span<const std::uint32_t> words, const GridSpec& grid);

}  // namespace stepmap::kernels
