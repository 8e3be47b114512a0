#include "reference/camera_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stepmap::reference {

double depth_under_body(double x, double y, std::span<const BodyBox> body, double margin) {
  double best = -std::numeric_limits<double>::infinity();
  for (const BodyBox& b : body) {
    // The box frame's x and y of the floor point (x, y, 0): the box's footprint on the floor.
    const Eigen::Matrix3d Rt = b.T_world_box.linear().transpose();
    const Eigen::Vector3d t = b.T_world_box.translation();
    const double lx = Rt(0, 0) * (x - t.x()) + Rt(0, 1) * (y - t.y()) - Rt(0, 2) * t.z();
    const double ly = Rt(1, 0) * (x - t.x()) + Rt(1, 1) * (y - t.y()) - Rt(1, 2) * t.z();
    best = std::max(best, std::min(b.size.x() / 2 + margin - std::abs(lx),
                                   b.size.y() / 2 + margin - std::abs(ly)));
  }
  return best;
}

std::vector<std::uint32_t> segment_floor(std::span<const std::uint32_t> rgba,
                                         std::span<const std::uint32_t> last_seen,
                                         std::uint32_t pitch, const GridSpec& grid,
                                         std::span<const ColourClass> classes,
                                         std::span<const BodyBox> body, double margin) {
  std::vector<std::uint32_t> out(grid.cell_count(), kSegmentUnseen);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t m = std::size_t{j} * pitch + i;
      if (last_seen[m] == 0xFFFFFFFFu) continue;
      const std::uint32_t c = rgba[m];
      const Yuv q = rgb_to_yuv(c & 0xFF, (c >> 8) & 0xFF, (c >> 16) & 0xFF);
      std::uint32_t value = kSegmentFloor;
      for (std::size_t k = 0; k < classes.size(); ++k) {
        if (classes[k].contains(q)) {
          value = kSegmentClass0 + static_cast<std::uint32_t>(k);
          break;
        }
      }
      if (value != kSegmentFloor && !body.empty() &&
          depth_under_body(grid.cell_centre_x(i), grid.cell_centre_y(j), body, margin) > 0) {
        value = kSegmentFloor;
      }
      out[grid.index(i, j)] = value;
    }
  }
  return out;
}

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
