#pragma once
// The cost to reach the goal on an empty floor, exactly, for every state of the planner's lattice:
// the planner's second heuristic term, for the turns and the side steps that the distance field
// cannot see (it knows how far a sole is from the goal, not which way the robot faces). Near the
// goal that is most of the cost: a robot beside its goal and facing away must turn before it can
// walk there, and with distance alone the search floods the plateau of turning steps
// (docs/PERFORMANCE.md, "The free-space table as a proven bound").
//
// A proven lower bound, because it is the exact cost-to-go of a relaxation of the planner's own
// graph. The planner's lattice is laid in the goal stance's frame (origin midway between the
// goal soles, x along the goal heading) whenever it uses this table, so a library step from a
// lattice state lands, after the planner's rounding, at a fixed offset in cells and heading bins
// that depends only on the heading bin and the step: the same offsets here and in the search. The
// relaxation drops what the map and the other foot forbid (obstacles, heights, the swing, the
// soles' overlap) and prices the closing step at zero; every step of a real plan is a step of
// the relaxed graph at the same cost, so the table never exceeds the cost of a real plan, and it
// is consistent. Built once per robot and lattice by a backward Dijkstra from the goal region
// (the last-placed sole within the goal tolerance of its goal sole), with costs rounded down to
// 1/512.
//
// States: the foot placed last and its lattice indices (i, j, heading bin b) in the goal frame,
// at x = i q, y = (j + shift / 2) q, theta = b 2 pi / bins. The goal soles are n = round(w / q)
// cells apart (w the stance width), at y = +-n q / 2: with n odd the rows lie at half-cell offsets
// (shift 1) so that both soles are on the lattice, and the width is kept exactly where the
// lattice allows. The library is the mirror image for right support, and the goal stance is
// symmetric about the frame's x axis, so a right foot placed last at (i, j, b) costs what a left
// one at (i, -j - shift, -b) does: the table holds the left foot.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "stepmap/core/robot_model.h"
#include "stepmap/planner/footstep.h"

namespace stepmap::planner {

struct StepCosts {
  double step_cost = 1.0, turn_cost = 0.2, side_cost = 1.0;
  double goal_tolerance_xy = 0.05, goal_tolerance_theta = 0.175;
};

// The most one step moves the last-placed foot (`one`) and turns it (`turn`), lattice rounding
// included; `mid`: the most a step moves the last-placed sole's virtual midpoint, the point half
// the stance width to its inner side (where the stance midpoint is when the other foot stands
// nominally).
struct StepReach {
  double one = 0, turn = 0, mid = 0;
};

// The virtual midpoint of a sole placed last on `side`: half the stance width inward.
inline void virtual_midpoint(Foot side, const FootPose& sole, double stance_width, double& x,
                             double& y) {
  const double k = (side == Foot::Left ? 0.5 : -0.5) * stance_width;
  x = sole.x + k * std::sin(sole.theta);
  y = sole.y - k * std::cos(sole.theta);
}

// A lower bound on the cost of reaching the goal from step counts alone, and a consistent one: a
// step costs at least step_cost and moves the last-placed sole at most reach.one (here
// `sole_distance` from the nearer goal sole), its virtual midpoint at most reach.mid
// (`mid_distance` from the nearer goal sole's virtual midpoint) and turns at most reach.turn
// (`turn` off the goal heading); at the goal test all three are within the goal tolerance. The
// midpoint's count is the tight one: a forward step moves the last-placed sole 0.36 m (it lands
// beside the other) but the midpoint 0.30 m. The planner's first heuristic term, and the
// table's bound on what lies beyond it.
double steps_lower_bound(double sole_distance, double mid_distance, double turn,
                         const StepCosts& costs, const StepReach& reach, double stance_width);
// The virtual midpoint's reach of the goal test (mid_goal_tolerance), and steps_lower_bound
// with it given: the search computes it once, not per state.
double mid_goal_tolerance(const StepCosts& costs, double stance_width);
double steps_lower_bound_within(double sole_distance, double mid_distance, double turn,
                                const StepCosts& costs, const StepReach& reach,
                                double mid_tolerance);

class FreeSpaceCost {
 public:
  // Costs are held in units of 1/kUnits, rounded down; kSaturated units and more are stored as
  // kSaturated (still a lower bound).
  static constexpr double kUnits = 512.0;
  static constexpr std::uint16_t kSaturated = 0xFFFF;

  FreeSpaceCost() = default;
  // The table over |i|, |j| <= half, half the smaller of ceil(range / lattice_xy) and what
  // `max_cells` cells allow at `heading_bins` headings. A path that leaves the table is priced
  // from where it leaves by steps_lower_bound over lattice_reach(), as the planner prices it.
  static FreeSpaceCost build(const RobotModel& robot, const StepCosts& costs, double lattice_xy,
                             std::uint32_t heading_bins, double range, std::size_t max_cells);

  // build(), or the table an earlier call with the same arguments made, while any holder of it
  // lives: planners of one robot and lattice share one (it is immutable, and its build takes
  // from a tenth of a second to seconds).
  static std::shared_ptr<const FreeSpaceCost> shared(const RobotModel& robot,
                                                     const StepCosts& costs, double lattice_xy,
                                                     std::uint32_t heading_bins, double range,
                                                     std::size_t max_cells);

  // The exact reach of a step and its largest turn on a lattice in the goal frame
  // (every step from a lattice state lands at a fixed offset there): tighter than a reach that
  // allows for rounding anywhere, and what bounds a state on that lattice.
  static StepReach lattice_reach(const RobotModel& robot, double lattice_xy,
                                 std::uint32_t heading_bins);

  // The rows' half-cell shift (0 or 1) and where the goal soles lie across the goal heading
  // (+- n q / 2): the planner lays its lattice and puts its goal exactly so.
  static int row_shift(double stance_width, double lattice_xy);
  static double goal_sole_y(double stance_width, double lattice_xy);

  bool empty() const { return cost_.empty(); }
  // A lower bound on the cost still to pay when the foot on `side` was placed last at lattice
  // indices (i, j, b) of the goal frame, b in [0, heading_bins); negative outside the table.
  double at(Foot side, long i, long j, long b) const {
    if (side == Foot::Right) {
      j = -j - shift_;
      b = b == 0 ? 0 : static_cast<long>(bins_) - b;
    }
    const long h = half_;
    if (i < -h || i > h || j < -h || j > h) return -1.0;
    return cost_[(std::size_t(j + h) * side_ + std::size_t(i + h)) * bins_ + std::size_t(b)] /
           kUnits;
  }

  int half() const { return half_; }

 private:
  int half_ = 0, shift_ = 0;
  std::uint32_t side_ = 0, bins_ = 0;
  std::vector<std::uint16_t> cost_;  // [j][i][b], the left foot placed last
};

}  // namespace stepmap::planner
