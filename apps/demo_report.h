#pragma once
// What `stepmap demo` writes when its loop ends: the final maps and their pictures,
// footsteps.json (the run's figures, the map scores and the log), report.md (the figures as a
// table, with the keyframes) and a line on stdout.
#include <cstdint>
#include <string>

#include "stepmap/apps/demo_scoring.h"
#include "stepmap/apps/demo_world.h"
#include "stepmap/core/robot_model.h"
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
  std::uint32_t video_frames = 0;  // in demo.mp4, at 4 a second
};

// The final maps into `out`: occupancy.yaml/.pgm and height.yaml/.tiff (the data), and
// occupancy.png and height.png with their legends and the soles the robot stepped on (for
// people; core/map_picture.h).
Status write_final_maps(const std::string& out, const mapping::MapOutputs& maps,
                        const loop::RunLog& log, const RobotModel& robot);

// footsteps.json, report.md and report.html (apps/html_page.h) into run.out; the summary line
// on stdout unless `quiet`.
Status write_demo_report(const DemoRun& run, const loop::RunLog& log, bool quiet);

}  // namespace stepmap::apps
