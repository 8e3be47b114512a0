#pragma once
// The floor mosaic (paper 000, section III-B): a top-down colour image of the floor on a GridSpec,
// overwritten cell by cell as frames see it, with the index of the frame that last wrote each cell.
#include <cstdint>
#include <limits>
#include <vector>

#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"

namespace stepmap {

struct FloorMosaic {
  GridSpec grid{};
  std::vector<std::uint32_t> rgba;       // pack_rgba per cell, 0 where never seen
  std::vector<std::uint32_t> last_seen;  // frame index per cell, kNeverSeen where never seen

  static FloorMosaic blank(const GridSpec& g) {
    return FloorMosaic{g, std::vector<std::uint32_t>(g.cell_count(), 0u),
                       std::vector<std::uint32_t>(g.cell_count(), kNeverSeen)};
  }
  std::size_t seen_cells() const;
};

// For people: an RGB image with row 0 = the highest y (north up, as map files are stored) and
// never-seen cells drawn in `unseen` grey.
ImageRGB8 mosaic_to_image(const FloorMosaic& mosaic, std::uint8_t unseen = 64);

}  // namespace stepmap
