#include "stepmap/kernels/mask_layer.h"

namespace stepmap::kernels {

std::vector<std::uint32_t> pack_mask(std::span<const std::uint32_t> cells, const GridSpec& grid) {
  const std::size_t per_row = mask_words_per_row(grid.width);
  std::vector<std::uint32_t> words(per_row * grid.height, 0u);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      if (cells[grid.index(i, j)] != 0) words[j * per_row + i / 32] |= 1u << (i % 32);
    }
  }
  return words;
}

std::vector<std::uint32_t> unpack_mask(std::span<const std::uint32_t> words, const GridSpec& grid) {
  const std::size_t per_row = mask_words_per_row(grid.width);
  std::vector<std::uint32_t> cells(grid.cell_count(), 0u);
  if (words.size() < per_row * grid.height) return cells;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i)
      cells[grid.index(i, j)] = (words[j * per_row + i / 32] >> (i % 32)) & 1u;
  }
  return cells;
}

}  // namespace stepmap::kernels
