#include "loop/planner_view.h"

#include <cmath>
#include <numbers>

#include "planner/geometry.h"

namespace stepmap::loop {

void stand_on_soles(const RobotModel& robot, const planner::PlannerOptions& options,
                    const Soles& measured, OccupancyGrid& occupancy, HeightMap* heights) {
  const GridSpec& g = occupancy.grid;
  const double q = options.lattice_xy, bin = 2 * std::numbers::pi / options.heading_bins;
  std::array<planner::FootPose, 4> soles;
  std::array<double, 4> sole_z;
  for (std::size_t f = 0; f < 2; ++f) {
    const planner::FootPose& p = measured.pose[f];
    soles[f] = p;
    soles[f + 2] = {std::round(p.x / q) * q, std::round(p.y / q) * q,
                    std::round(p.theta / bin) * bin};
    sole_z[f] = sole_z[f + 2] = measured.z[f];
  }
  for (std::size_t f = 0; f < soles.size(); ++f) {
    const auto corners = planner::foot_corners(soles[f], robot.foot_length, robot.foot_width);
    const std::vector<planner::Vec2> sole(corners.begin(), corners.end());
    planner::for_each_covered_cell(g, sole, [&](std::uint32_t i, std::uint32_t j) {
      const std::size_t cell = g.index(i, j);
      occupancy.cells[cell] = kOccFree;
      if (heights && cell < heights->height.size())
        heights->height[cell] = static_cast<float>(sole_z[f]);
      return true;
    });
  }
}

Status make_planner_view(const PlannerViewSettings& settings, const RobotModel& robot,
                         const planner::PlannerOptions& options, const OccupancyGrid& occupancy,
                         const HeightMap* heights, const Soles& soles, double margin,
                         OccupancyGrid& view_occupancy, HeightMap& view_heights) {
  if (heights &&
      (!(heights->grid == occupancy.grid) || heights->height.size() != occupancy.cells.size()))
    return make_error("the planner's view: the height map is not on the occupancy grid's grid");
  view_occupancy = occupancy;
  if (settings.unknown_is_free) {
    for (std::int8_t& c : view_occupancy.cells) {
      if (c == kOccUnknown) c = kOccFree;
    }
  }
  if (heights) {
    view_heights = *heights;
    // A height no sensor has measured is the floor's, as an unseen cell is open floor.
    for (float& h : view_heights.height) {
      if (!std::isfinite(h)) h = 0.0f;
    }
    for (std::size_t c = 0; c < view_occupancy.cells.size(); ++c) {
      if (view_heights.height[c] > settings.tall_m) view_occupancy.cells[c] = kOccOccupied;
    }
  } else {
    view_heights = HeightMap{};
  }
  inflate_occupied(view_occupancy, margin);
  stand_on_soles(robot, options, soles, view_occupancy, heights ? &view_heights : nullptr);
  return ok_status();
}

}  // namespace stepmap::loop
