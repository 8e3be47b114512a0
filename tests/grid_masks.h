#pragma once
// The simulator's truth masks on a grid (seen-floor masks, sensor footprints) and the maps'
// obstacle masks are PNGs with row 0 = the highest y, as map images are stored. For the tests:
// read one as row-major cells with row 0 = the lowest y, as GridSpec indexes them.
#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "stepmap/core/grid_spec.h"

namespace stepmap::test {

// 1 where the pixel is non-zero; empty when the file is unreadable or not the grid's size.
inline std::vector<std::uint8_t> read_grid_png(const std::filesystem::path& file,
                                               const GridSpec& grid) {
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  std::vector<std::uint8_t> mask;
  if (image.empty() || static_cast<std::uint32_t>(image.cols) != grid.width ||
      static_cast<std::uint32_t>(image.rows) != grid.height) {
    return mask;
  }
  mask.resize(grid.cell_count());
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      mask[grid.index(i, j)] =
          image.at<std::uint8_t>(static_cast<int>(grid.height - 1 - j), static_cast<int>(i)) != 0;
    }
  }
  return mask;
}

}  // namespace stepmap::test
