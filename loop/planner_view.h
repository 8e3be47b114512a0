#pragma once
// The planner's view of the maps: the policy that turns what the sensors mapped into the terrain
// a footstep planner plans on. What no sensor has seen is open floor or wall, as the robot's set-up
// says; what is too tall to step onto is an obstacle; obstacles grow by a margin; and where the
// robot stands is floor it stands on. The maps it reads are never changed; the view is its own
// copy, remade whole for each frame and each margin.
#include <array>
#include <limits>
#include <vector>

#include "base/result.h"
#include "core/height_map.h"
#include "core/occupancy_grid.h"
#include "core/robot_model.h"
#include "planner/planner.h"

namespace stepmap::loop {

struct PlannerViewSettings {
  // true: a cell no sensor has seen is open floor (the robot replans as it sees more); false: it
  // stays unknown, which the planner refuses to step on.
  bool unknown_is_free = true;
  // Heights above this are obstacles in the occupancy layer too, with its margin [m] (the planner
  // would otherwise set a sole down on the last cell before a box's edge). Infinity: off.
  double tall_m = std::numeric_limits<double>::infinity();
  // The obstacles' margins, tried in turn while no plan is found (an obstacle seen late, or set
  // down next to the robot, can box the robot in): never empty, the first is the normal one.
  std::vector<double> margins = {0.0};
  // The occupancy grid's obstacles are flat (stepped over, never on): Terrain::create's flag.
  bool flat_obstacles = false;
};

// The soles where the robot stands, as localized, and their heights (from the legs) [m].
struct Soles {
  std::array<planner::FootPose, 2> pose;  // left, right
  std::array<double, 2> z{0, 0};
};

// Where the robot stands is floor it stands on, whatever the maps say there now (something moved
// next to it, or a sensor last saw a leg there): the cells under each sole become free, and with a
// height map, the sole's height. Otherwise the planner refuses the very stance the robot is in,
// and the robot stops for good. Both the soles as measured and as the planner snaps them to its
// lattice spacing and heading bins (`options`) in the map's frame are freed, every cell a sole
// touches (a sliver counts). Where the planner lays its lattice in the goal's frame (the
// free-space table), its snapped soles can lie a fraction of a cell from these.
void stand_on_soles(const RobotModel& robot, const planner::PlannerOptions& options,
                    const Soles& soles, OccupancyGrid& occupancy, HeightMap* heights);

// The view of `occupancy` (and `heights`, which may be null) at `margin`, into `view_occupancy`
// and `view_heights` (left empty without heights). An error, with the view untouched, when the
// height map is not on the occupancy grid's grid.
Status make_planner_view(const PlannerViewSettings& settings, const RobotModel& robot,
                         const planner::PlannerOptions& options, const OccupancyGrid& occupancy,
                         const HeightMap* heights, const Soles& soles, double margin,
                         OccupancyGrid& view_occupancy, HeightMap& view_heights);

}  // namespace stepmap::loop
