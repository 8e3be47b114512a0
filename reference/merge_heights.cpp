#include "stepmap/reference/merge_heights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stepmap/core/depth_rays.h"

namespace stepmap::reference {

void merge_heights(std::span<const std::uint32_t> frame_heights,
                   std::span<const std::uint32_t> frame_counts, std::uint32_t frame_index,
                   bool cumulative_max, HeightLayers& map) {
  for (std::size_t i = 0; i < frame_counts.size(); ++i) {
    if (frame_counts[i] == 0) continue;
    const float h = height_from_ordered(frame_heights[i]);
    const float old = map.height[i];
    map.height[i] = (cumulative_max && !std::isnan(old)) ? std::max(old, h) : h;
    map.count[i] += frame_counts[i];
    map.last_seen[i] = frame_index;
  }
}

}  // namespace stepmap::reference
