#include "stepmap/apps/demo_report.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

#include "stepmap/apps/html_page.h"
#include "stepmap/apps/run_charts.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/map_picture.h"
#include "stepmap/core/occupancy_grid.h"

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

std::string fixed(double v, int digits = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

// The run's figures as rows of (what, value), for report.md and report.html alike.
std::vector<std::pair<std::string, std::string>> figure_rows(const DemoRun& run,
                                                             const loop::LoopTotals& t) {
  const PerStep p = per_step(run, t);
  const ScoreSummary& s = run.scores;
  const auto n = [](std::size_t v) {
    return std::to_string(v);
  };
  return {
      {"replans (at every stance change)", n(t.replans)},
      {"replans reusing the previous plan", n(t.reused)},
      {"no plan", n(t.no_plan)},
      {"replans on smaller obstacle margins (boxed in)", n(t.relaxed)},
      {"replans cut short by the budget or deadline (a partial plan)", n(t.partial)},
      {"goals the planner refused (e.g. a foothold not flat enough)", n(t.goal_refused)},
      {"largest step between the map under a sole and the legs' height",
       std::isnan(t.max_sole_step) ? std::string("no height map")
                                   : std::to_string(std::lround(1000 * t.max_sole_step)) + " mm"},
      {"deadline overruns (> " + fixed(1000 * run.deadline_s) + " ms + 1 ms)", n(t.overruns)},
      {"closest sole to an obstacle (truth)", fixed(1000 * t.min_clearance) + " mm"},
      {"soles on an obstacle (truth)", n(t.collisions)},
      {"stance from mocap + encoders, mean error",
       fixed(run.stance_error_mm_sum / p.frames) + " mm"},
      {"height map RMSE against the truth, worst of " + n(s.frames) +
           " frames (every fifth and the last, over what the depth sensor saw)",
       fixed(1000 * s.height_rmse) + " mm (" + fixed(100 * s.height_coverage) +
           " % or more observed)"},
      {"the same over all scored frames together: height RMSE, camera obstacles IoU",
       fixed(1000 * s.pooled_height_rmse) + " mm, " + fixed(s.pooled_iou, 3)},
      {"camera obstacles IoU against the truth, worst of " + n(s.iou_frames) +
           " frames with obstacles in view (10 cm from solids left out)",
       fixed(s.obstacle_iou) + " (" + fixed(100 * s.camera_coverage) + " % or more mapped)"},
      {"render (simulator) per step", fixed(p.render_ms) + " ms"},
      {"mocap fit and chain per step", fixed(p.localize_ms) + " ms"},
      {"camera + depth paths with readback (" + run.device + ")", fixed(p.device_ms) + " ms"},
      {"planning per step", fixed(p.plan_ms) + " ms"},
      {"frames per second of the loop (localize, maps, plan; rendering left out)",
       fixed(1000 / std::max(p.loop_ms, 1e-3))},
      {"bytes up / down per step",
       std::to_string(run.traffic.bytes_up / static_cast<std::uint64_t>(p.frames)) + " / " +
           std::to_string(run.traffic.bytes_down / static_cast<std::uint64_t>(p.frames))},
  };
}

std::string outcome(const DemoRun& run, const loop::LoopTotals& t) {
  return (t.reached ? std::string("Reached the goal") : "Stopped: " + t.stop_reason) + " after " +
         std::to_string(t.steps) + " steps (" + fixed(run.wall_s) + " s on " + run.device + ").";
}

const char* kKeyframeCaption =
    "the floor as the robot knows it: mosaic, camera obstacles red, depth obstacles blue, plan "
    "yellow, steps taken white, goal magenta";

std::string title_of(const DemoRun& run) {
  return "stepmap demo: " + run.scene + ", " + run.robot + ", seed " + std::to_string(run.seed);
}

std::string markdown(const DemoRun& run, const loop::LoopTotals& t, const RunChartsDrawn& charts) {
  std::ostringstream md;
  md << "# " << title_of(run) << "\n\n" << outcome(run, t) << "\n\n| figure | value |\n|---|---|\n";
  for (const auto& [what, value] : figure_rows(run, t))
    md << "| " << what << " | " << value << " |\n";
  md << "\nKeyframes (" << kKeyframeCaption << "):\n\n";
  for (const std::string& name : pictures_in(run.out, "step_"))
    md << "![" << name << "](" << name << ")\n";
  md << "\n## Charts along the run\n\n";
  for (const auto& [file, caption] : charts.drawn)
    md << caption << ":\n\n![" << file << "](" << file << ")\n\n";
  if (!charts.missing.empty()) md << charts.missing << ".\n";
  return md.str();
}

HtmlPage html_page(const DemoRun& run, const loop::LoopTotals& t, std::uint32_t video_frames,
                   const RunChartsDrawn& charts) {
  HtmlPage page;
  page.title = title_of(run);
  page.summary = outcome(run, t);
  page.figures = figure_rows(run, t);
  if (fs::exists(fs::path(run.out) / "demo.mp4")) {
    page.video = "demo.mp4";
    page.video_frames = video_frames;
  }
  page.images = {{"height.png", "the final height map, with the soles the robot stepped on"},
                 {"occupancy.png", "the camera's final occupancy grid, with the soles"}};
  page.images.insert(page.images.end(), charts.drawn.begin(), charts.drawn.end());
  if (!charts.missing.empty()) page.notes.push_back(charts.missing + ".");
  for (const std::string& name : pictures_in(run.out, "step_"))
    page.images.push_back({name, name.substr(0, name.size() - 4) + ": " + kKeyframeCaption});
  return page;
}

}  // namespace

Status write_final_maps(const std::string& out, const mapping::MapOutputs& maps,
                        const loop::RunLog& log, const RobotModel& robot) {
  std::vector<MapOutline> soles;
  for (const loop::Landing& l : log.landings) {
    MapOutline sole;
    const Eigen::Vector2d c(l.x, l.y), ax(std::cos(l.yaw), std::sin(l.yaw)), ay(-ax.y(), ax.x());
    const double hl = robot.foot_length / 2, hw = robot.foot_width / 2;
    sole.corners = {c + hl * ax + hw * ay, c - hl * ax + hw * ay, c - hl * ax - hw * ay,
                    c + hl * ax - hw * ay};
    sole.rgb = l.left ? std::array<std::uint8_t, 3>{30, 110, 255}
                      : std::array<std::uint8_t, 3>{255, 140, 30};
    sole.legend = l.left ? "left sole" : "right sole";
    soles.push_back(std::move(sole));
  }
  const fs::path folder(out);
  STEPMAP_TRY(write_occupancy_map((folder / "occupancy.yaml").string(), maps.occupancy));
  STEPMAP_TRY(write_height_map((folder / "height.yaml").string(), maps.heights));
  STEPMAP_TRY(write_occupancy_png((folder / "occupancy.png").string(), maps.occupancy, soles));
  return write_height_png((folder / "height.png").string(), maps.heights, -0.05f, 0.6f, soles);
}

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
      {"wall_s", run.wall_s},
      {"video_frames", run.video_frames}};
  STEPMAP_TRY(log.write_json((fs::path(run.out) / "footsteps.json").string(), std::move(report)));
  // The charts never fail the run: without them the reports say why, and so does a warning.
  const RunChartsDrawn charts = draw_run_charts(run.out, log.entries, title_of(run));
  if (!charts.missing.empty()) spdlog::warn("demo: {}", charts.missing);
  STEPMAP_TRY(
      write_text_atomically((fs::path(run.out) / "report.md").string(), markdown(run, t, charts)));
  STEPMAP_TRY(write_html((fs::path(run.out) / "report.html").string(),
                         html_page(run, t, run.video_frames, charts)));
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
