#include "stepmap/reference/scatter_max_heights.h"

#include <cmath>

#include "stepmap/core/depth_rays.h"

namespace stepmap::reference {

void scatter_max_heights(std::span<const Point4> points, const GridSpec& grid,
                         std::vector<std::uint32_t>& heights, std::vector<std::uint32_t>& counts) {
  heights.assign(grid.cell_count(), 0u);
  counts.assign(grid.cell_count(), 0u);
  const float x0 = static_cast<float>(grid.x0), y0 = static_cast<float>(grid.y0);
  const float inverse = static_cast<float>(1.0 / grid.resolution);
  for (const Point4& q : points) {
    if (q[3] == 0.0f) continue;
    const float fx = std::floor((q[0] - x0) * inverse);
    const float fy = std::floor((q[1] - y0) * inverse);
    if (!(fx >= 0.0f && fy >= 0.0f && fx < static_cast<float>(grid.width) &&
          fy < static_cast<float>(grid.height))) {
      continue;
    }
    const std::size_t cell =
        static_cast<std::size_t>(fy) * grid.width + static_cast<std::size_t>(fx);
    heights[cell] = std::max(heights[cell], ordered_height(q[2]));
    ++counts[cell];
  }
}

}  // namespace stepmap::reference
