#pragma once
// Charts along a closed-loop run (`stepmap demo`, `stepmap run overhead`), from its log
// (loop::RunLog::entries, footsteps.json's and run.json's "log"): the wall time of each stage per
// stance change, the expansions and the reuse of each replan, and the clearance of each sole that
// landed. run_charts decides what each chart shows; draw_run_charts has apps/run_chart.py draw
// them (apps/python_charts.h) into the output folder.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace stepmap::apps {

// One chart: its file in the output folder, its caption in the reports, and the series that
// apps/run_chart.py draws (its docstring has the layout).
struct RunChart {
  std::string file;
  std::string caption;
  nlohmann::json series;
};

// The run's charts, in the reports' order, whatever the log holds (a chart with nothing to show
// says so in its panel):
// * charts_stages.png: per stance change, the entries' `stage_ms` stacked (render, localize,
//   maps, plan first, then any other stage by name) [ms];
// * charts_plans.png: per replan, its expansions by plan status, and the steps of the plan with
//   those reused from the previous plan;
// * charts_clearance.png: per step, the clearance of the sole that landed [cm], with a line at 0.
// The experimenter's `event`s are dotted lines on each. `title` heads every chart.
std::vector<RunChart> run_charts(const nlohmann::json& log, const std::string& title);

// What draw_run_charts did: the charts drawn (file, caption), in order, and why any is missing,
// as a sentence without its full stop ("No charts: ..." or "Some charts are missing: ..."; empty
// when all were drawn).
struct RunChartsDrawn {
  std::vector<std::pair<std::string, std::string>> drawn;
  std::string missing;
};

// run_charts' charts as PNGs into `folder`. Never fails the run: a missing python3, matplotlib
// (the Debian package python3-matplotlib) or run_chart.py, or a chart that fails, is said in
// `missing`, for a warning and the reports.
RunChartsDrawn draw_run_charts(const std::string& folder, const nlohmann::json& log,
                               const std::string& title);

}  // namespace stepmap::apps
