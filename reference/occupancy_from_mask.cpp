#include "stepmap/reference/occupancy_from_mask.h"

#include "stepmap/reference/segment_floor.h"

namespace stepmap::reference {

std::vector<std::uint32_t> occupancy_from_mask(std::span<const std::uint32_t> mask,
                                               std::span<const std::uint32_t> segment,
                                               const GridSpec& fine, const GridSpec& coarse) {
  std::vector<std::uint32_t> out(coarse.cell_count(), 255u);
  const CellCover cover = cell_cover(fine, coarse);
  for (std::uint32_t cj = 0; cj < coarse.height; ++cj) {
    for (std::uint32_t ci = 0; ci < coarse.width; ++ci) {
      bool occupied = false, seen = false;
      for (std::int32_t j = cover.rows[cj][0]; j <= cover.rows[cj][1]; ++j) {
        for (std::int32_t i = cover.columns[ci][0]; i <= cover.columns[ci][1]; ++i) {
          const std::size_t index =
              static_cast<std::size_t>(j) * fine.width + static_cast<std::size_t>(i);
          occupied = occupied || mask[index] != 0;
          seen = seen || segment[index] != kSegmentUnseen;
        }
      }
      out[coarse.index(ci, cj)] = occupied ? 100u : (seen ? 0u : 255u);
    }
  }
  return out;
}

}  // namespace stepmap::reference
