#pragma once
// What `stepmap demo` writes when its loop ends: footsteps.json (the run's figures, the map scores
// and the log), report.md (the figures as a table, with the keyframes) and a line on stdout.
#include <cstdint>
#include <string>

#include "stepmap/apps/demo_scoring.h"
#include "stepmap/apps/demo_world.h"
#include "stepmap/loop/run_log.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

struct DemoRun {
  std::string scene, robot, out;
  std::uint64_t seed = 1;
  std::string device;  // the map builder's label
  mapping::MapTraffic traffic;
  double deadline_s = 0;  // the planner's per replan
  StageTimes times;
  double stance_error_mm_sum = 0;
  ScoreSummary scores;
  double wall_s = 0;
};

// footsteps.json and report.md into run.out; the summary line on stdout unless `quiet`.
Status write_demo_report(const DemoRun& run, const loop::RunLog& log, bool quiet);

}  // namespace stepmap::apps
