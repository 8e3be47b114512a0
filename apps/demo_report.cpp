#include "stepmap/apps/demo_report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <vector>

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// The figures per frame perceived, and the loop's own rate without the rendering.
struct PerStep {
  double frames, render_ms, localize_ms, device_ms, plan_ms, loop_ms;
};

PerStep per_step(const DemoRun& run, const loop::LoopTotals& t) {
  const double n = static_cast<double>(std::max<std::size_t>(t.frames, 1));
  PerStep p{n,
            1000 * run.times.render / n,
            1000 * run.times.localize / n,
            1000 * run.times.device / n,
            1000 * t.decide_s / n,
            0};
  p.loop_ms = p.localize_ms + p.device_ms + p.plan_ms;
  return p;
}

void write_markdown(const DemoRun& run, const loop::LoopTotals& t, std::ostream& md) {
  const PerStep p = per_step(run, t);
  const ScoreSummary& s = run.scores;
  md << std::fixed << std::setprecision(1);
  md << "# stepmap demo: " << run.scene << ", " << run.robot << ", seed " << run.seed << "\n\n"
     << (t.reached ? "Reached the goal" : "Stopped: " + t.stop_reason) << " after " << t.steps
     << " steps (" << run.wall_s << " s on " << run.device << ").\n\n"
     << "| figure | value |\n|---|---|\n"
     << "| replans (at every stance change) | " << t.replans << " |\n"
     << "| replans reusing the previous plan | " << t.reused << " |\n"
     << "| no plan | " << t.no_plan << " |\n"
     << "| replans on smaller obstacle margins (boxed in) | " << t.relaxed << " |\n"
     << "| replans cut short by the budget or deadline (a partial plan) | " << t.partial << " |\n"
     << "| goals the planner refused (e.g. a foothold not flat enough) | " << t.goal_refused
     << " |\n"
     << "| largest step between the map under a sole and the legs' height | "
     << (std::isnan(t.max_sole_step) ? std::string("no height map")
                                     : std::to_string(std::lround(1000 * t.max_sole_step)) + " mm")
     << " |\n"
     << "| deadline overruns (> " << 1000 * run.deadline_s << " ms + 1 ms) | " << t.overruns
     << " |\n"
     << "| closest sole to an obstacle (truth) | " << 1000 * t.min_clearance << " mm |\n"
     << "| soles on an obstacle (truth) | " << t.collisions << " |\n"
     << "| stance from mocap + encoders, mean error | " << run.stance_error_mm_sum / p.frames
     << " mm |\n"
     << "| height map RMSE against the truth, worst of " << s.frames
     << " frames (every fifth and the last, over what the depth sensor saw) | "
     << 1000 * s.height_rmse << " mm (" << 100 * s.height_coverage << " % or more observed) |\n"
     << "| the same over all scored frames together: height RMSE, camera obstacles IoU | "
     << 1000 * s.pooled_height_rmse << " mm, " << std::setprecision(3) << s.pooled_iou
     << std::setprecision(1) << " |\n"
     << "| camera obstacles IoU against the truth, worst of " << s.iou_frames
     << " frames with obstacles in view (10 cm from solids left out) | " << s.obstacle_iou << " ("
     << 100 * s.camera_coverage << " % or more mapped) |\n"
     << "| render (simulator) per step | " << p.render_ms << " ms |\n"
     << "| mocap fit and chain per step | " << p.localize_ms << " ms |\n"
     << "| camera + depth paths with readback (" << run.device << ") | " << p.device_ms << " ms |\n"
     << "| planning per step | " << p.plan_ms << " ms |\n"
     << "| frames per second of the loop (localize, maps, plan; rendering left out) | "
     << 1000 / std::max(p.loop_ms, 1e-3) << " |\n"
     << "| bytes up / down per step | " << run.traffic.bytes_up / p.frames << " / "
     << run.traffic.bytes_down / p.frames << " |\n\n"
     << "Keyframes (the floor as the robot knows it: mosaic, camera obstacles red, depth "
        "obstacles blue, plan yellow, steps taken white, goal magenta):\n\n";
  std::vector<std::string> keyframes;
  for (const auto& entry : fs::directory_iterator(run.out)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("step_", 0) == 0) keyframes.push_back(name);
  }
  std::sort(keyframes.begin(), keyframes.end());
  for (const std::string& name : keyframes) md << "![" << name << "](" << name << ")\n";
}

}  // namespace

Status write_demo_report(const DemoRun& run, const loop::RunLog& log, bool quiet) {
  const loop::LoopTotals& t = log.totals;
  const PerStep p = per_step(run, t);
  const ScoreSummary& s = run.scores;
  nlohmann::json report{
      {"scene", run.scene},
      {"robot", run.robot},
      {"seed", run.seed},
      {"device", run.device},
      {"reached", t.reached},
      {"stop_reason", t.reached ? "" : t.stop_reason},
      {"steps", t.steps},
      {"replans", t.replans},
      {"replans_with_reuse", t.reused},
      {"no_plan", t.no_plan},
      {"replans_on_smaller_margins", t.relaxed},
      {"partial_plans", t.partial},
      {"goal_refusals", t.goal_refused},
      {"max_sole_step_m",
       std::isnan(t.max_sole_step) ? nlohmann::json(nullptr) : nlohmann::json(t.max_sole_step)},
      {"deadline_overruns", t.overruns},
      {"min_clearance_m", t.min_clearance},
      {"collisions", t.collisions},
      {"stance_error_mm_mean", run.stance_error_mm_sum / p.frames},
      {"height_rmse_m", s.height_rmse},
      {"height_cells", s.height_cells},
      {"height_coverage", s.height_coverage},
      {"camera_obstacle_iou", s.obstacle_iou},
      {"camera_iou_frames", s.iou_frames},
      {"height_rmse_all_frames_m", s.pooled_height_rmse},
      {"camera_obstacle_iou_all_frames", s.pooled_iou},
      {"camera_coverage", s.camera_coverage},
      {"map_scores", s.frames_json},
      {"ms_per_step",
       {{"total", 1000 * t.stepped_s / std::max<double>(1.0, double(t.steps))},
        {"render", p.render_ms},
        {"localize", p.localize_ms},
        {"device", p.device_ms},
        {"plan", p.plan_ms}}},
      {"bytes_up_per_step", run.traffic.bytes_up / p.frames},
      {"bytes_down_per_step", run.traffic.bytes_down / p.frames},
      {"wall_s", run.wall_s}};
  STEPMAP_TRY(log.write_json((fs::path(run.out) / "footsteps.json").string(), std::move(report)));
  {
    std::ofstream md(fs::path(run.out) / "report.md");
    write_markdown(run, t, md);
    if (!md.flush()) return make_error(run.out + "/report.md: cannot write");
  }
  if (!quiet)
    std::printf(
        "demo %s (seed %llu): %s after %zu steps; %zu replans (%zu reusing), %zu overruns; closest "
        "sole %.0f mm, %zu collisions; heights %.1f mm RMSE, camera obstacles IoU %.3f; %.1f s\n",
        run.scene.c_str(), static_cast<unsigned long long>(run.seed),
        t.reached ? "reached the goal" : ("stopped: " + t.stop_reason).c_str(), t.steps, t.replans,
        t.reused, t.overruns, 1000 * t.min_clearance, t.collisions, 1000 * s.height_rmse,
        s.obstacle_iou, run.wall_s);
  return ok_status();
}

}  // namespace stepmap::apps
