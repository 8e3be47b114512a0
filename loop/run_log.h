#pragma once
// What a closed-loop run did, as it goes: one JSON entry per stance change, the footsteps as a
// CSV written as each lands, and the totals the reports are made of. The JSON file is written
// whole or not at all.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/planner/planner.h"

namespace stepmap::loop {

// Where a footstep landed, and when.
struct Landing {
  bool left = true;
  double x = 0, y = 0, yaw = 0;
  double landed_at = 0;  // [s] on the robot's clock
  // To the nearest obstacle's true footprint (<= 0: on it), where a truth is known (the
  // simulator); NaN elsewhere.
  double clearance_m = std::numeric_limits<double>::quiet_NaN();
};

struct LoopTotals {
  bool reached = false;
  std::string stop_reason;  // when not reached
  std::size_t frames = 0;   // stance changes perceived (not refused)
  std::size_t steps = 0, replans = 0, reused = 0, no_plan = 0, refused = 0, overruns = 0;
  std::size_t relaxed = 0;       // replans on a smaller margin than the first
  std::size_t partial = 0;       // replans cut short by the deadline or budget (a partial plan)
  std::size_t goal_refused = 0;  // stance changes whose perceived goal the planner refused
  // The largest step, over the frames, between the map's height under a sole and the legs' height
  // of that sole [m]: a map whose floor sits off the robot's own soles (NaN: no height map).
  double max_sole_step = std::numeric_limits<double>::quiet_NaN();
  std::size_t collisions = 0;  // landings with a known clearance <= 0
  double min_clearance = std::numeric_limits<double>::infinity();
  double plan_time_s = 0, max_plan_time_s = 0;  // the planner's own, over the replans
  double decide_s = 0;   // wall time from the percept to the plan: view, planner, goal, search
  double stepped_s = 0;  // wall time of the cycles that ended in a step
  double now = 0;        // the robot's clock when the loop ended
};

class RunLog {
 public:
  // `csv_path` empty: no CSV.
  static Result<RunLog> open(const std::string& csv_path);

  LoopTotals totals;
  nlohmann::json entries = nlohmann::json::array();
  std::vector<Landing> landings;  // every step taken, in order (the pictures draw them)

  // A footstep taken at stance change k toward `planned`.
  void add_step(std::uint32_t k, const Landing& landing, const planner::Footstep& planned);
  // status, steps, cost, bound, expansions, time_ms, reused_steps.
  static nlohmann::json plan_json(const planner::PlanResult& plan);
  // The layout of the reports write_json writes (footsteps.json, run.json; docs/FORMATS.md):
  // raised when a field changes meaning or goes, not when one is added.
  static constexpr int kSchema = 1;
  // `report` with the entries as "log" and `schema`, to `path` through a temporary file.
  Status write_json(const std::string& path, nlohmann::json report) const;

 private:
  std::ofstream csv_;
};

}  // namespace stepmap::loop
