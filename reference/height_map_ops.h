#pragma once
// Scalar oracles of merge_heights.comp and median_heights.comp: the frame-to-map merge (observed
// cells take the frame's value, or the cumulative maximum; count and last-seen layers) and the
// unknown-aware median filter (3x3 or 5x5; holes filled when enough neighbours are known).
#include <cstdint>
#include <span>
#include <vector>

#include "core/grid_spec.h"

namespace stepmap::reference {

struct HeightLayers {
  std::vector<float> height;  // metres, NaN = unknown
  std::vector<std::uint32_t> count;
  std::vector<std::uint32_t> last_seen;
};

void merge_heights(std::span<const std::uint32_t> frame_heights,
                   std::span<const std::uint32_t> frame_counts, std::uint32_t frame_index,
                   bool cumulative_max, HeightLayers& map);

// radius 1 (3x3) or 2 (5x5); an unknown cell is filled when >= min_known neighbours are known.
void median_heights(std::span<const float> source, const GridSpec& grid, std::uint32_t radius,
                    std::uint32_t min_known, std::vector<float>& target);

}  // namespace stepmap::reference
