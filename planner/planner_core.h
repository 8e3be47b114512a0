#pragma once
// The machinery behind the FootstepPlanner facade (planner.h), one part per file: the lattice
// (lattice.cpp: snap, keys, steps, expansion, step validity over the Terrain, the foothold cache),
// the heuristic (heuristic.cpp: the distance field, the free-space table and the heading field),
// the search (lattice_search.h: the lattice as WeightedAStar's graph, and its goals), replanning
// (replan.cpp: keep, improve, rejoin) and the joystick (joystick.cpp). Internal to planner/.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/distance_field.h"
#include "stepmap/planner/foothold_cache.h"
#include "stepmap/planner/footstep.h"
#include "stepmap/planner/free_space_cost.h"
#include "stepmap/planner/growth_budget.h"
#include "stepmap/planner/heading_field.h"
#include "stepmap/planner/plan_types.h"
#include "stepmap/planner/stance_key.h"
#include "stepmap/planner/terrain.h"
#include "stepmap/planner/weighted_astar.h"

namespace stepmap::planner {

class PlannerCore {
 public:
  // FootstepPlanner's calls, with the meaning planner.h gives them.
  static Result<PlannerCore> create(RobotModel robot, Terrain terrain, PlannerOptions options,
                                    Clock clock);
  Status set_goal(const Stance& goal);
  const Stance& goal() const { return goal_; }
  PlanResult plan(const Stance& start);
  PlanResult replan(const Stance& current, const PlanResult& previous);
  const Terrain& terrain() const { return terrain_; }
  Terrain& mutable_terrain() { return terrain_; }
  void terrain_changed(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1);
  Status update_maps(const OccupancyGrid* occupancy, const HeightMap* heights,
                     std::optional<CellBox> within);
  bool step_valid(const Stance& from, const Footstep& to, double* cost = nullptr) const;
  bool at_goal(const Stance& s) const;
  Result<Footstep> joystick_step(const Stance& current, double forward, double left,
                                 double turn) const;
  const RobotModel& robot() const { return robot_; }
  const PlannerOptions& options() const { return options_; }
  PlannerOptions& mutable_options() { return options_; }
  const DistanceField& heuristic() const { return field_; }
  double heuristic_upkeep_s() const { return upkeep_s_; }
  Result<Stance> lattice_stance(const Stance& s) const;
  std::vector<std::pair<Stance, double>> successors(const Stance& s) const;
  bool goal_test(const Stance& s, Footstep* closing, int& count, double& cost) const {
    return can_close(s, closing, count, cost);
  }
  double heuristic_at(const Stance& s) {
    settle_heuristic_fully();
    return h(s);
  }
  double heading_lower_bound(const Stance& s) {
    settle_heuristic_fully();
    const FootPose& f = s.foot(s.support);
    return heading_in_use() && on_lattice(f) ? heading_value(s.support, lattice_key(f)) : -1.0;
  }

 private:
  struct LatticeGraph;  // the lattice as the search's graph
  struct StanceGoal;    // the search's goal: the goal stance, reached by a closing step
  struct RejoinGoal;    // or a stance along the still-valid tail of the previous plan
  PlannerCore() = default;
  FootPose snap(const FootPose& p) const;
  Stance snap(const Stance& s) const;
  // The heuristic: a proven lower bound on the cost still to pay, and consistent. The larger of
  // the step counts (over the straight distance, the distance field's, the virtual midpoint's
  // distance, and the turn) and the free-space table where it applies (a state on the lattice,
  // the goal a nominal stance).
  double h(const Stance& s) const;
  // Settles the distance field as far as a search from `s` looks (DistanceField::settle_around,
  // from both soles); its time is upkeep.
  void settle_heuristic(const Stance& s);
  void settle_heuristic_fully();
  // The heading field seeded for the current goal, map and lattice frame (when stale).
  void reseed_heading();
  // For reseed_heading, over blocks of m x m lattice cells (bx x by of them): each block's range
  // of distance-field values (the field settled everywhere first), and the relaxed moves from
  // each (foot placed last, bin) with the cheapest move's cost.
  std::vector<HeadingField::Range> heading_block_ranges(long m, std::uint32_t bx, std::uint32_t by);
  std::vector<std::vector<HeadingMove>> heading_moves(long m, double& min_cost) const;
  bool heading_in_use() const { return options_.heading_heuristic && has_goal_ && !heading_stale_; }
  // The heading field's bound for a last-placed foot of the given lattice key; < 0 off the map.
  double heading_value(Foot placed_last, std::uint64_t key) const;
  std::uint32_t heading_state(Foot placed_last, std::uint64_t key) const;  // max(): off the map
  // h of a state on the lattice, its last-placed foot's lattice key given: the same value, without
  // the trigonometry and the rounding (the key holds the cell and the heading bin).
  double h_lattice(const Stance& s, std::uint64_t key) const;
  double h_core(const Stance& s, double c, double sn, const StepReach& reach, double table) const;
  // The lattice frame's coordinates of a pose: (x, y) along and across its heading, theta from it.
  FootPose to_lattice_frame(const FootPose& p) const;
  StepCosts step_costs() const;
  StepReach step_reach() const { return {reach_, max_turn_, mid_reach_}; }
  // A lower bound on the cost of the steps that move the last-placed foot `distance` metres and
  // turn it by `turn` radians onto a pose of the same foot (two steps at least, unless already
  // there) or of the other foot (one at least).
  double steps_to_pose_lower_bound(double distance, double turn, bool same_foot) const;
  // The stance the robot stands in, its heights filled in from the map: why it cannot stand there
  // (off the map, on an obstacle or on cells of unknown height), or empty. An uneven sole is no
  // reason (Foothold::uneven).
  std::string stand(Stance& s) const;
  Foothold foothold(const FootPose& p) const;
  std::uint64_t lattice_key(const FootPose& f) const;  // the lattice cell and heading bin of a foot
  // The pose of a lattice key's cell and heading bin (what snap() gives for poses of that key).
  FootPose lattice_pose(std::uint64_t key) const;
  // Whether a pose lies on the lattice (snap() leaves it where it is).
  bool on_lattice(const FootPose& f) const;
  void set_lattice_frame(const FootPose& frame);
  Foothold foothold(const FootPose& p, std::uint64_t key) const;
  // What every step from one stance shares (the search tries the whole library from each): the
  // support foot's heading as cos and sin, and both soles.
  struct SupportFrame {
    double c = 1, s = 0;
    std::array<Vec2, 4> stand_sole{}, lift_sole{};
  };
  SupportFrame support_frame(const Stance& from) const;
  // A library step's landing from `from`, snapped to the lattice.
  FootPose landing(const Stance& from, const SupportFrame& frame, const StepDelta& step) const;
  // The stance after stepping onto `landed` (a landing above) and its cost, if the step is valid.
  bool transition(const Stance& from, const SupportFrame& frame, const FootPose& landed, Stance& to,
                  double& cost) const;
  // Every valid step from `from`, in library order: skip(landing key) is asked first (true: not
  // wanted, before any check), then visit(next stance, cost, landing key). `support_key`: the
  // lattice key of from's support foot when it lies on the lattice (then the steps come from
  // lattice_steps_, in integers), else null. On the lattice, prefetch(landing key) is called for
  // every step before the first is checked, and the landings' foothold slots are prefetched: a
  // search's tables outgrow the caches, and its probes would otherwise wait on memory one by one.
  template <class Skip, class Visit, class Prefetch>
  void expand(const Stance& from, const std::uint64_t* support_key, Skip&& skip, Visit&& visit,
              Prefetch&& prefetch) const;
  template <class Skip, class Visit>
  void expand(const Stance& from, const std::uint64_t* support_key, Skip&& skip,
              Visit&& visit) const {
    expand(from, support_key, skip, visit, [](std::uint64_t) {});
  }
  // What a step checks of the map once the landing is known: its foothold (by lattice key), the
  // step's rise or drop, the swing and the legs. Gives the landing's height.
  bool landing_clear(const Stance& from, const SupportFrame& frame, const FootPose& landed,
                     const std::array<Vec2, 4>& land, const Foothold& fh) const;
  // step_valid with the frame of `from`; also gives the landing's height (its foothold's z).
  bool step_valid(const Stance& from, const SupportFrame& frame, const Footstep& to, double* cost,
                  double* landed_z = nullptr) const;
  // The goal test of the search, with the steps that close the plan (`count` of them into
  // closing[0..1]) and their cost: none at the goal; one where the last-placed foot is within
  // tolerance of its goal foot and the other foot can step exactly onto its own goal pose; else
  // two where the other foot can step exactly onto its goal pose within closing_reach_ and the
  // last-placed foot then exactly onto its own, unless the heading field is on (without the pair,
  // a search whose lattice step seldom lands within the tolerance wanders about the goal for
  // thousands of expansions).
  bool can_close(const Stance& s, Footstep* closing, int& count, double& cost) const;
  bool within_goal_tolerance(const Stance& s, Foot f) const;
  // Weighted A* from `start` (and the seeds, each the child of the one before) to `goal`, which
  // gives the heuristic, the goal test with the steps that close the plan, and the bound.
  // expansion_cap > 0 ends the search after that many expansions, as a partial plan.
  template <class Goal>
  PlanResult search(const Goal& goal, const Stance& start,
                    const std::vector<std::pair<Stance, double>>& seeds, double incumbent_cost,
                    double epsilon, double t0, std::size_t expansion_cap = 0);
  // A plan made of the previous one (kept whole, or repaired), from `current`: kept when it is
  // provably within reuse_epsilon of optimal, else the full search runs with it as the incumbent
  // and it stays only when nothing cheaper exists, with the bound that search proves.
  PlanResult keep_or_improve(PlanResult kept, const Stance& current,
                             const std::vector<std::pair<Stance, double>>& prefix, double t0);
  // Steps around a blockage of `previous` (its first invalid step is `blocked`; `prefix` the
  // valid stances before it, from `current`) back onto the still-valid rest of it. Found, or
  // NoPlan when there is no such tail or no short way onto it.
  PlanResult rejoin(const Stance& current, const PlanResult& previous, std::size_t blocked,
                    const std::vector<std::pair<Stance, double>>& prefix, double t0);

  RobotModel robot_;
  Terrain terrain_;
  PlannerOptions options_;
  Clock clock_;
  Stance goal_{};
  bool has_goal_ = false;
  DistanceField field_;
  std::shared_ptr<const FreeSpaceCost> free_space_;  // null: no table
  HeadingField heading_;
  bool heading_stale_ = true;  // the goal or the map changed since it was seeded
  // The heading field's blocks: m x m lattice cells, from lattice indices (i0, j0) on.
  std::uint32_t heading_m_ = 1;
  long heading_i0_ = 0, heading_j0_ = 0;
  StepReach lattice_reach_;  // with the table: the goal-frame lattice's exact reach
  StepReach closing_reach_;  // the least of the reaches h counts by: a pair closing's first step
  bool free_space_goal_ = false;  // the goal is the nominal stance the table was built for
  // The lattice's origin and axes: the map's, or with the free-space table the goal stance's
  // midpoint and heading (set_goal).
  FootPose lattice_frame_{};
  double lattice_cos_ = 1, lattice_sin_ = 0;
  // Each heading bin's world heading, and its cosine and sine, for the current lattice frame:
  // poses on the lattice take their heading from here, so a bin's trigonometry is done once.
  std::vector<double> bin_theta_, bin_cos_, bin_sin_;
  // A library step from a support foot on the lattice at heading bin b (of the lattice frame)
  // lands at fixed offsets, whatever the cell: di, dj cells and heading bin `bin` (the lattice's
  // rounding of the exact landing). Whether it lies within the library's envelope and clear of
  // the support sole, and its cost, depend on the two poses' relation alone, so they are decided
  // here once. [(support * heading_bins + b) * steps + k]
  struct LatticeStep {
    std::int32_t di = 0, dj = 0;
    std::uint32_t bin = 0;
    bool ok = false;
    double cost = 0;
  };
  std::vector<LatticeStep> lattice_steps_;
  double sole_radius_ = 0;         // half the sole's diagonal [m]
  double mid_tolerance_ = 0;       // mid_goal_tolerance() of the options [m]
  double lattice_row_offset_ = 0;  // rows at y = (j + offset) q in the frame: 0 or 1/2
  double reach_ = 0;               // the farthest a step lands from the support foot [m]
  double reach2_ = 0;              // the farthest the same foot lands after two steps [m]
  double max_turn_ = 0;            // the largest turn of one step, lattice rounding included [rad]
  double mid_reach_ = 0;  // the most a step moves the virtual midpoint (free_space_cost.h) [m]
  Vec2 goal_mid_[2];      // the goal soles' virtual midpoints, left and right
  StepBox envelope_;      // the step library's bounding box
  double upkeep_s_ = 0;
  std::size_t expansions_this_call_ = 0;  // against max_expansions
  // Computed footholds by lattice key; const queries fill it.
  mutable FootholdCache footholds_;
  WeightedAStar<Stance, StanceKey, StanceKeyHash> search_;  // its tables, kept between searches
};

}  // namespace stepmap::planner
