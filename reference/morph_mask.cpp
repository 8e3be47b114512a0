#include "stepmap/reference/morph_mask.h"

#include <algorithm>

#include "stepmap/reference/segment_floor.h"

namespace stepmap::reference {

namespace {

// One separable pass: min (erode) or max (dilate) over `size` cells along x or y.
std::vector<std::uint32_t> pass(const std::vector<std::uint32_t>& src, std::uint32_t w,
                                std::uint32_t h, std::uint32_t size, bool along_x, bool dilate) {
  std::vector<std::uint32_t> dst(src.size());
  const int anchor = static_cast<int>(size / 2);
  const int first = -anchor, last = static_cast<int>(size) - 1 - anchor;
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const int at = static_cast<int>(along_x ? x : y);
      const int extent = static_cast<int>(along_x ? w : h);
      std::uint32_t result = dilate ? 0u : 1u;
      for (int d = first; d <= last; ++d) {
        const int k = at + d;
        if (k < 0 || k >= extent) continue;
        const std::size_t index = along_x ? std::size_t{y} * w + static_cast<std::size_t>(k)
                                          : static_cast<std::size_t>(k) * w + x;
        result = dilate ? std::max(result, src[index]) : std::min(result, src[index]);
      }
      dst[std::size_t{y} * w + x] = result;
    }
  }
  return dst;
}

}  // namespace

std::vector<std::uint32_t> open_obstacles(std::span<const std::uint32_t> segment,
                                          std::uint32_t width, std::uint32_t height,
                                          std::uint32_t kx, std::uint32_t ky) {
  std::vector<std::uint32_t> mask(segment.size());
  for (std::size_t i = 0; i < segment.size(); ++i) mask[i] = segment[i] >= kSegmentClass0 ? 1 : 0;
  mask = pass(mask, width, height, kx, true, false);
  mask = pass(mask, width, height, ky, false, false);
  mask = pass(mask, width, height, kx, true, true);
  return pass(mask, width, height, ky, false, true);
}

}  // namespace stepmap::reference
