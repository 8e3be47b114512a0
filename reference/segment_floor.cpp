#include "stepmap/reference/segment_floor.h"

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
      if (last_seen[m] == kNeverSeen) continue;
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

}  // namespace stepmap::reference
