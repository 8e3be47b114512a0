#include "stepmap/apps/demo_scoring.h"

#include <algorithm>
#include <cmath>

namespace stepmap::apps {

MapScore score_maps(const sim::TracedScene& world, const GridSpec& grid,
                    const sim::CameraRays& camera_rays, const sim::CameraRays& depth_rays,
                    const LastView& view, const OccupancyGrid& camera_map, const HeightMap& heights,
                    double depth_far) {
  MapScore m;
  const HeightMap truth = sim::truth_height_map(world, grid, 3);
  const sim::FloorTruth floor = sim::truth_floor(world, grid, 3);
  // The camera's view less its edge, two cells deep: a cell the frame saw only in part (at the
  // image's border, or beside the robot's legs, which the warp masks with a margin) is not written
  // by the warp, and a sliver of an obstacle there would score as missed.
  const auto camera_view = sim::seen_floor_cells(world, camera_rays, view.T_world_camera, grid);
  std::vector<std::uint8_t> camera_seen(camera_view.size(), 0);
  for (std::uint32_t j = 2; j + 2 < grid.height; ++j) {
    for (std::uint32_t i = 2; i + 2 < grid.width; ++i) {
      bool all = true;
      for (int dj = -2; dj <= 2 && all; ++dj)
        for (int di = -2; di <= 2 && all; ++di)
          all =
              camera_view[grid.index(std::uint32_t(int(i) + di), std::uint32_t(int(j) + dj))] != 0;
      camera_seen[grid.index(i, j)] = all ? 1 : 0;
    }
  }
  // Nor does the warp write a cell whose line of sight passes within its margin (3 cm) of the
  // robot's own boxes (by design: at the robot's feet that floor shows a leg as often as not).
  const Eigen::Vector3d eye = view.T_world_camera.translation();
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t c = grid.index(i, j);
      if (camera_seen[c] &&
          line_of_sight_blocked(eye, grid.x0 + (i + 0.5) * grid.resolution,
                                grid.y0 + (j + 0.5) * grid.resolution, view.body, 0.03))
        camera_seen[c] = 0;
    }
  }
  const auto depth_seen =
      sim::seen_top_cells(world, depth_rays, view.T_world_depth, truth, depth_far);
  // Cells within 10 cm of a solid obstacle's footprint: the solid layer grown as the planner's
  // margins are.
  OccupancyGrid near_solid = OccupancyGrid::filled(grid, kOccFree);
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    if (floor.solid[c]) near_solid.cells[c] = kOccOccupied;
  }
  inflate_occupied(near_solid, 0.10);
  double sum = 0;
  std::size_t depth_total = 0, inter = 0, uni = 0, camera_mapped = 0;
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    if (depth_seen[c]) {
      ++depth_total;
      if (std::isfinite(heights.height[c]) && std::isfinite(truth.height[c])) {
        const double d = heights.height[c] - truth.height[c];
        sum += d * d;
        ++m.height_cells;
      }
    }
    if (!camera_seen[c] || near_solid.cells[c] == kOccOccupied) continue;
    ++m.camera_cells;
    if (camera_map.cells[c] == kOccUnknown) continue;
    ++camera_mapped;
    const bool mapped = camera_map.cells[c] == kOccOccupied, real = floor.patch[c] != 0;
    inter += mapped && real;
    uni += mapped || real;
  }
  m.height_rmse = m.height_cells ? std::sqrt(sum / double(m.height_cells)) : 0.0;
  m.height_coverage = depth_total ? double(m.height_cells) / double(depth_total) : 0.0;
  m.camera_coverage = m.camera_cells ? double(camera_mapped) / double(m.camera_cells) : 0.0;
  m.obstacle_iou = uni ? double(inter) / double(uni) : 1.0;
  m.obstacle_cells = uni;
  m.obstacle_common = inter;
  m.height_sq_sum = sum;
  return m;
}

ScoreSummary summarize_scores(const std::vector<MapScore>& scores) {
  ScoreSummary s;
  s.frames = scores.size();
  double pooled_sq = 0;
  std::size_t pooled_cells = 0, pooled_common = 0, pooled_union = 0;
  for (const MapScore& m : scores) {
    pooled_sq += m.height_sq_sum;
    pooled_cells += m.height_cells;
    pooled_common += m.obstacle_common;
    pooled_union += m.obstacle_cells;
    s.height_rmse = std::max(s.height_rmse, m.height_rmse);
    s.height_cells += m.height_cells;
    s.height_coverage = std::min(s.height_coverage, m.height_coverage);
    s.camera_coverage = std::min(s.camera_coverage, m.camera_coverage);
    if (m.obstacle_cells >= 50) {
      s.obstacle_iou = std::min(s.obstacle_iou, m.obstacle_iou);
      ++s.iou_frames;
    }
    s.frames_json.push_back({{"frame", m.frame},
                             {"height_rmse_m", m.height_rmse},
                             {"height_cells", m.height_cells},
                             {"height_coverage", m.height_coverage},
                             {"camera_cells", m.camera_cells},
                             {"camera_coverage", m.camera_coverage},
                             {"obstacle_cells", m.obstacle_cells},
                             {"camera_obstacle_iou", m.obstacle_iou}});
  }
  s.pooled_height_rmse = pooled_cells ? std::sqrt(pooled_sq / double(pooled_cells)) : 0;
  s.pooled_iou = pooled_union ? double(pooled_common) / double(pooled_union) : 1.0;
  return s;
}

}  // namespace stepmap::apps
