#include "stepmap/reference/median_heights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stepmap/core/depth_rays.h"

namespace stepmap::reference {

void median_heights(std::span<const float> source, const GridSpec& grid, std::uint32_t radius,
                    std::uint32_t min_known, std::vector<float>& target) {
  target.assign(source.size(), std::numeric_limits<float>::quiet_NaN());
  const int r = static_cast<int>(radius);
  std::vector<float> window;
  for (std::uint32_t y = 0; y < grid.height; ++y) {
    for (std::uint32_t x = 0; x < grid.width; ++x) {
      window.clear();
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const long xx = static_cast<long>(x) + dx, yy = static_cast<long>(y) + dy;
          if (xx < 0 || yy < 0 || xx >= static_cast<long>(grid.width) ||
              yy >= static_cast<long>(grid.height))
            continue;
          const float s =
              source[static_cast<std::size_t>(yy) * grid.width + static_cast<std::size_t>(xx)];
          if (!std::isnan(s)) window.push_back(s);
        }
      }
      const std::size_t i = grid.index(x, y);
      const bool known = !std::isnan(source[i]);
      if (window.empty() || (!known && window.size() < min_known)) continue;
      std::sort(window.begin(), window.end());
      target[i] = window[(window.size() - 1) / 2];
    }
  }
}

}  // namespace stepmap::reference
