#pragma once
// The planner's view of the maps: the policy that turns what the sensors mapped into the terrain
// a footstep planner plans on. What no sensor has seen is open floor or wall, as the robot's set-up
// says; what is too tall to step onto is an obstacle; obstacles grow by a margin; and where the
// robot stands is floor it stands on. The maps it reads are never changed.
//
// make_planner_view makes the view whole, from the maps alone. PlannerView keeps one view per
// margin across frames and redoes only the cells a frame changed (the changed maps' cells grown by
// the margin, and the soles' cells before and after), and tells the planner that box, so neither
// a frame nor a step onto a smaller margin redoes the whole grid. Both give the same cells.
#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/planner.h"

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

// The view, kept across frames: update() with each frame's maps and soles, then take() the view
// at a margin with the box of cells in which it may differ from the view take() last gave. Its
// cells are those make_planner_view gives for the same maps, soles and margin.
class PlannerView {
 public:
  PlannerView(PlannerViewSettings settings, RobotModel robot, planner::PlannerOptions options);

  // This frame's maps (`heights` may be null, and is for every frame if for the first) and soles.
  // An error, with the view as it was, when the height map is not on the occupancy grid's grid or
  // the maps are not those of the first frame (another grid, a height map come or gone).
  Status update(const OccupancyGrid& occupancy, const HeightMap* heights, const Soles& soles);

  struct Taken {
    const OccupancyGrid* occupancy = nullptr;
    const HeightMap* heights = nullptr;  // null without a height map
    // No cell outside it differs from the view take() gave last: the whole grid on the first
    // take and whenever the margin is not the last one's.
    CellBox changed;
  };
  // The view at settings.margins[m], brought up to date. Valid until the next update() or take().
  Taken take(std::size_t m);

  const PlannerViewSettings& settings() const { return settings_; }
  // Per sole (left, right) as last given: the median of the map's known heights under it minus
  // the legs' height [m]; NaN without a height map or with no known cell under the sole. Where a
  // map's floor sits off the robot's own soles, a foothold next to them starts with that step.
  std::array<double, 2> sole_step() const;

 private:
  struct Layer {
    OccupancyGrid occupancy;
    HeightMap heights;
    CellBox stale;  // cells whose view is not this frame's
    bool made = false;
  };
  void redo(Layer& layer, double margin, const CellBox& box) const;
  CellBox sole_cells(const Soles& soles) const;

  PlannerViewSettings settings_;
  RobotModel robot_;
  planner::PlannerOptions options_;
  bool started_ = false, with_heights_ = false;
  OccupancyGrid occupancy_;  // the maps as last given
  HeightMap heights_;
  Soles soles_{};
  CellBox soles_box_;
  std::vector<Layer> layers_;  // per margin
  std::optional<std::size_t> last_taken_;
};

}  // namespace stepmap::loop
