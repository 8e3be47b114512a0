#include "stepmap/core/floor_mosaic.h"

#include <algorithm>

namespace stepmap {

std::size_t FloorMosaic::seen_cells() const {
  return static_cast<std::size_t>(std::count_if(last_seen.begin(), last_seen.end(),
                                                [](std::uint32_t s) { return s != kNeverSeen; }));
}

ImageRGB8 mosaic_to_image(const FloorMosaic& mosaic, std::uint8_t unseen) {
  const GridSpec& g = mosaic.grid;
  ImageRGB8 image(g.width, g.height);
  for (std::uint32_t j = 0; j < g.height; ++j) {
    const std::uint32_t row = g.height - 1 - j;  // map files put the highest y in row 0
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t cell = g.index(i, j);
      std::uint8_t* px = image.at(i, row);
      if (mosaic.last_seen[cell] == kNeverSeen) {
        px[0] = px[1] = px[2] = unseen;
      } else {
        for (int c = 0; c < 3; ++c) px[c] = channel_of(mosaic.rgba[cell], c);
      }
    }
  }
  return image;
}

}  // namespace stepmap
