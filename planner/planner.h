#pragma once
// Footstep planning on the CPU (paper 000 section V, after Chestnutt et al.; paper 001 section
// II): A* over the robot's step library on a lattice (1 cm, 5 degree headings by default), with
// the admissible distance-field heuristic, weighted and anytime modes, a hard deadline with the
// best partial plan, replanning that reuses the still-valid part of the previous plan, and a
// joystick mode. Its options and results are in plan_types.h; docs/planner.md maps its parts.
//
// A search state is the foot placed last (as in SBPL's footstep planner); each node keeps the
// stance it was reached with, so a step's swing (from where the swing foot stands to where it
// lands) is always checked for the real stance. With `stance_states` the state is the whole
// stance instead, which makes the search exact over stances at a large cost in states.
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/distance_field.h"
#include "stepmap/planner/footstep.h"
#include "stepmap/planner/plan_types.h"
#include "stepmap/planner/terrain.h"

namespace stepmap::planner {

class PlannerCore;  // planner_core.h

class FootstepPlanner {
 public:
  static Result<FootstepPlanner> create(RobotModel robot, Terrain terrain,
                                        PlannerOptions options = {},
                                        Clock clock = steady_clock_seconds());
  FootstepPlanner(FootstepPlanner&&) noexcept;
  FootstepPlanner& operator=(FootstepPlanner&&) noexcept;
  ~FootstepPlanner();

  // The goal stance; the heuristic is built (first goal) or moved (later goals).
  Status set_goal(const Stance& goal);
  const Stance& goal() const;

  PlanResult plan(const Stance& start);
  // Replans from `current`, a stance along `previous` (the robot stepped), keeping what of
  // `previous` is still valid on the current map and for the current goal.
  PlanResult replan(const Stance& current, const PlanResult& previous);

  // Edit the map through mutable_terrain(), then report the changed box of primary-grid cells:
  // the heuristic is repaired there and foothold results in it are forgotten.
  const Terrain& terrain() const;
  Terrain& mutable_terrain();
  void terrain_changed(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1);
  // A new frame of the maps the planner was created with (null: a map it does not have): the
  // cells that differ are copied into the terrain and their bounding box reported as above.
  // `within`: the caller knows that no cell outside this box changed, and only it is compared.
  // An error, with the terrain untouched, when a map is missing or its grid differs.
  Status update_maps(const OccupancyGrid* occupancy, const HeightMap* heights,
                     std::optional<CellBox> within = std::nullopt);

  // Whether stepping from `from` with its non-support foot to `to` is valid; its cost.
  bool step_valid(const Stance& from, const Footstep& to, double* cost = nullptr) const;
  // Both feet within tolerance of the goal stance.
  bool at_goal(const Stance& s) const;

  // Joystick: the safe step from `current` closest to moving the stance midpoint by (forward,
  // left) metres and `turn` radians; when the way ahead is blocked, a side step toward the freer
  // side. An error when no step is safe.
  Result<Footstep> joystick_step(const Stance& current, double forward, double left,
                                 double turn) const;

  const RobotModel& robot() const;
  const PlannerOptions& options() const;
  PlannerOptions& mutable_options();
  const DistanceField& heuristic() const;
  // The heuristic's upkeep since the goal or the map last changed [s]: the field's build, move
  // or repair, and the settling that plans and replans since then did (distance_field.h).
  double heuristic_upkeep_s() const;

  // The search graph, for oracles: a stance on the lattice (support = the foot placed last, z
  // filled in), its valid successors with their costs, and the goal test with its closing step.
  Result<Stance> lattice_stance(const Stance& s) const;
  std::vector<std::pair<Stance, double>> successors(const Stance& s) const;
  bool goal_test(const Stance& s, Footstep* closing, int& count, double& cost) const;
  // The search's heuristic at a stance: a proven lower bound on the cost still to pay, and
  // consistent over the graph above. For oracles, on the distance field settled everywhere (a
  // search sees it capped at its frontier, min(d, F): distance_field.h).
  double heuristic_at(const Stance& s);
  // The heading field's term alone at a stance on the lattice, settled everywhere (for oracles);
  // -1 where it is not in use (option off, no goal, off the map).
  double heading_lower_bound(const Stance& s);

 private:
  explicit FootstepPlanner(std::unique_ptr<PlannerCore> core);
  std::unique_ptr<PlannerCore> core_;
};

}  // namespace stepmap::planner
