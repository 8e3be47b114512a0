// The charts along a closed-loop run (apps/run_charts.h): what each chart shows, decided from a
// hand-made log as loop::RunLog writes it (the stage times stacked in the loop's order, the
// expansions by plan status, the reuse, the clearance per sole in cm with its line at 0, the
// experimenter's events), a log that holds nothing or holds it malformed; and the drawing: three
// PNGs that decode to pictures, or, without the script, why there are none, without failing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "stepmap/apps/run_charts.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

using apps::RunChart;
using nlohmann::json;

// Four stance changes: a replan found (k 0), one partial with the box put down (k 1), a refused
// frame with no plan and no step (k 2), and a cycle without a plan (k 3).
json hand_made_log() {
  return json::parse(R"([
    {"k": 0, "t": 0.0,
     "stage_ms": {"plan": 40.0, "maps": 12.0, "render": 30.0, "localize": 1.5},
     "plan": {"status": "found", "expansions": 2500, "steps": 18, "reused_steps": 0},
     "step": {"foot": "left", "x": 0.1, "y": 0.0, "theta": 0.0, "clearance_m": 0.42}},
    {"k": 1, "t": 0.8, "event": "box_a put onto the path",
     "stage_ms": {"render": 31.0, "localize": 1.2, "maps": 11.0, "plan": 2.0, "extra": 0.5},
     "plan": {"status": "partial", "expansions": 600, "steps": 12, "reused_steps": 11},
     "step": {"foot": "right", "x": 0.2, "y": -0.2, "theta": 0.0, "clearance_m": -0.01}},
    {"k": 2, "t": 1.6, "refused": "no markers", "stage_ms": {"render": 29.0, "localize": 1.0}},
    {"k": 3, "t": 2.4, "stage_ms": {"render": 30.0, "localize": 1.1, "maps": 12.5, "plan": 9.0},
     "plan": {"status": "no plan", "expansions": 90, "steps": 0, "reused_steps": 0}}
  ])");
}

std::vector<std::string> labels(const json& panel) {
  std::vector<std::string> out;
  for (const json& s : panel["series"]) out.push_back(s["label"]);
  return out;
}

const json& values(const json& panel, std::size_t series) {
  return panel["series"][series]["values"];
}

TEST(RunCharts, ThreeChartsInTheReportsOrderWithTheirFilesAndCaptions) {
  const std::vector<RunChart> charts = apps::run_charts(hand_made_log(), "stepmap demo: test");
  ASSERT_EQ(charts.size(), 3u);
  EXPECT_EQ(charts[0].file, "charts_stages.png");
  EXPECT_EQ(charts[1].file, "charts_plans.png");
  EXPECT_EQ(charts[2].file, "charts_clearance.png");
  for (const RunChart& c : charts) {
    SCOPED_TRACE(c.file);
    EXPECT_FALSE(c.caption.empty());
    EXPECT_EQ(c.series["title"].get<std::string>().rfind("stepmap demo: test: ", 0), 0u);
    EXPECT_EQ(c.series["xlabel"], "stance change k");
    // Every chart spans the whole run, so that they line up.
    EXPECT_EQ(c.series["xlim"], json({-0.5, 3.5}));
    EXPECT_EQ(c.series["events"], json::parse(R"([{"x": 1, "label": "box_a put onto the path"}])"));
    for (const json& p : c.series["panels"]) {
      EXPECT_FALSE(p["ylabel"].get<std::string>().empty());
      EXPECT_FALSE(p["empty"].get<std::string>().empty());
      for (const json& s : p["series"]) EXPECT_EQ(s["values"].size(), c.series["x"].size());
    }
  }
}

TEST(RunCharts, StageTimesStackInTheLoopsOrderThenByName) {
  const RunChart c = apps::run_charts(hand_made_log(), "t")[0];
  EXPECT_EQ(c.series["x"], json({0, 1, 2, 3}));  // every cycle that timed a stage
  ASSERT_EQ(c.series["panels"].size(), 1u);
  const json& p = c.series["panels"][0];
  EXPECT_EQ(p["kind"], "stacked");
  EXPECT_EQ(p["ylabel"], "wall time [ms]");
  EXPECT_EQ(labels(p), (std::vector<std::string>{"render", "localize", "maps", "plan", "extra"}));
  EXPECT_EQ(values(p, 0), json({30.0, 31.0, 29.0, 30.0}));
  // The refused frame ran no maps and no plan: null, not 0.
  EXPECT_EQ(values(p, 2), json({12.0, 11.0, nullptr, 12.5}));
  EXPECT_EQ(values(p, 3), json({40.0, 2.0, nullptr, 9.0}));
  EXPECT_EQ(values(p, 4), json({nullptr, 0.5, nullptr, nullptr}));
  EXPECT_NE(c.caption.find("render, localize, maps, plan, extra"), std::string::npos) << c.caption;
}

TEST(RunCharts, ExpansionsByPlanStatusAndTheReusePerReplan) {
  const RunChart c = apps::run_charts(hand_made_log(), "t")[1];
  EXPECT_EQ(c.series["x"], json({0, 1, 3}));  // the replans only
  ASSERT_EQ(c.series["panels"].size(), 2u);
  const json& expansions = c.series["panels"][0];
  EXPECT_EQ(expansions["yscale"], "symlog");
  EXPECT_EQ(labels(expansions),
            (std::vector<std::string>{"plan found", "plan partial", "plan no plan"}));
  EXPECT_EQ(values(expansions, 0), json({2500, nullptr, nullptr}));
  EXPECT_EQ(values(expansions, 1), json({nullptr, 600, nullptr}));
  EXPECT_EQ(values(expansions, 2), json({nullptr, nullptr, 90}));
  const json& steps = c.series["panels"][1];
  EXPECT_EQ(steps["kind"], "lines");
  EXPECT_EQ(labels(steps),
            (std::vector<std::string>{"steps in the plan", "steps reused from the previous plan"}));
  EXPECT_EQ(values(steps, 0), json({18, 12, 0}));
  EXPECT_EQ(values(steps, 1), json({0, 11, 0}));
}

TEST(RunCharts, ClearancePerSoleInCentimetresWithALineAtZero) {
  const RunChart c = apps::run_charts(hand_made_log(), "t")[2];
  EXPECT_EQ(c.series["x"], json({0, 1}));  // the steps taken
  const json& p = c.series["panels"][0];
  EXPECT_EQ(p["ylabel"], "clearance [cm]");
  EXPECT_EQ(labels(p), (std::vector<std::string>{"left sole", "right sole"}));
  ASSERT_TRUE(values(p, 0)[0].is_number());
  EXPECT_NEAR(values(p, 0)[0].get<double>(), 42.0, 1e-9);
  EXPECT_TRUE(values(p, 0)[1].is_null());
  EXPECT_TRUE(values(p, 1)[0].is_null());
  EXPECT_NEAR(values(p, 1)[1].get<double>(), -1.0, 1e-9);  // on the obstacle: below the line
  ASSERT_EQ(p["hlines"].size(), 1u);
  EXPECT_EQ(p["hlines"][0]["y"], 0);
}

TEST(RunCharts, AnEmptyOrMalformedLogGivesChartsThatSayTheyHaveNothing) {
  for (const json& log :
       {json::array(), json::object(), json(nullptr), json::parse(R"([{"t": 1}, 7, {"k": "x"},
                            {"k": 0, "stage_ms": 3, "plan": "found", "step": {"clearance_m": "far"}},
                            {"k": 1, "plan": {"status": 4, "expansions": "many"}}])")}) {
    SCOPED_TRACE(log.dump());
    const std::vector<RunChart> charts = apps::run_charts(log, "t");
    ASSERT_EQ(charts.size(), 3u);
    for (const RunChart& c : charts) {
      for (const json& p : c.series["panels"]) {
        EXPECT_FALSE(p["empty"].get<std::string>().empty());
        for (const json& s : p["series"])
          for (const json& v : s["values"]) EXPECT_TRUE(v.is_null()) << c.file << ": " << s;
      }
    }
    EXPECT_TRUE(charts[0].series["panels"][0]["series"].empty()) << "no stage was timed";
    EXPECT_TRUE(charts[2].series["x"].empty()) << "no clearance known";
  }
}

TEST(RunCharts, WithoutTheScriptTheDrawingSaysWhyAndDrawsNothing) {
  test::TempDir share("run_charts_share"), out("run_charts_out");
  const char* old = std::getenv("STEPMAP_SHARE_DIR");
  const std::string saved = old ? old : "";
  ::setenv("STEPMAP_SHARE_DIR", share.path.c_str(), 1);  // a folder without run_chart.py
  const apps::RunChartsDrawn drawn = apps::draw_run_charts(out.path.string(), hand_made_log(), "t");
  if (old)
    ::setenv("STEPMAP_SHARE_DIR", saved.c_str(), 1);
  else
    ::unsetenv("STEPMAP_SHARE_DIR");
  EXPECT_TRUE(drawn.drawn.empty());
  EXPECT_EQ(drawn.missing.rfind("No charts: ", 0), 0u) << drawn.missing;
  EXPECT_NE(drawn.missing.find("run_chart.py"), std::string::npos) << drawn.missing;
  EXPECT_TRUE(std::filesystem::is_empty(out.path)) << "no file left behind";
}

TEST(RunCharts, DrawsThePngsWithMatplotlib) {
  test::TempDir out("run_charts_drawn");
  const apps::RunChartsDrawn drawn =
      apps::draw_run_charts(out.path.string(), hand_made_log(), "stepmap demo: test");
  if (drawn.missing.find("python3-matplotlib") != std::string::npos) {
    if (std::getenv("CI")) FAIL() << "matplotlib is missing where the charts are required";
    GTEST_SKIP() << "no matplotlib (Debian python3-matplotlib): " << drawn.missing;
  }
  EXPECT_EQ(drawn.missing, "");
  ASSERT_EQ(drawn.drawn.size(), 3u);
  for (const auto& [file, caption] : drawn.drawn) {
    SCOPED_TRACE(file);
    const cv::Mat png = cv::imread(out / file, cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << "not a decodable PNG";
    EXPECT_GT(png.cols, 400);
    EXPECT_GT(png.rows, 200);
    std::set<std::uint32_t> colours;
    for (int y = 0; y < png.rows; ++y)
      for (int x = 0; x < png.cols; ++x) {
        const cv::Vec3b p = png.at<cv::Vec3b>(y, x);
        colours.insert(std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
      }
    EXPECT_GT(colours.size(), 8u) << "a blank picture";
  }
  // Only the charts: the series' scratch files and the temporaries are gone.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(out.path)) ++files;
  EXPECT_EQ(files, 3u);
}

}  // namespace
}  // namespace stepmap
