#pragma once
// Scalar oracle of shaders/merge_heights.comp: a frame's height grid into the global map.
// Observed cells take the frame's height (or the cumulative maximum), its point count and the
// frame's index in the last-seen layer.
#include <cstdint>
#include <span>
#include <vector>

namespace stepmap::reference {

struct HeightLayers {
  std::vector<float> height;  // metres, NaN = unknown
  std::vector<std::uint32_t> count;
  std::vector<std::uint32_t> last_seen;
};

void merge_heights(std::span<const std::uint32_t> frame_heights,
                   std::span<const std::uint32_t> frame_counts, std::uint32_t frame_index,
                   bool cumulative_max, HeightLayers& map);

}  // namespace stepmap::reference
