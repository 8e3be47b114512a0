// `stepmap bench report` (apps/bench_report.h, apps/bench_report_run.h): Google Benchmark JSON
// read into runs (names split, the median aggregate preferred over the iterations' mean, counters
// and failures kept), the tables' figures and speed-ups read back from the rendered Markdown and
// held against the JSON's, the chart series, and end to end on the binary: report.md and a chart
// per family that decodes to a picture with each run's colour in it, and the clear errors (exit 2,
// nothing written) for a missing file, invalid JSON and JSON that is not benchmark output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "stepmap/apps/bench_report.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using namespace apps;
using test::run_stepmap;

// A device run with repetitions: warp's reference has iterations and every aggregate (its median
// differs from the iterations' mean, so the test sees which is used), vulkan only a median
// aggregate written without run_name, opencv one iteration; the device's limits; a stage
// without item counts; a benchmark that failed; Google Benchmark's NaN and Infinity (a counter's
// cv when its mean is 0), which JSON lacks.
const char* const kRunA = R"({
  "context": {"date": "2026-01-01T00:00:00", "host_name": "hostA", "num_cpus": 16,
              "library_build_type": "release", "caches": [], "device": "GPU A",
              "device_type": "discrete", "driver": "drv 1.2", "cpu": "CPU A",
              "note": "a \"NaN\" in a string"},
  "benchmarks": [
    {"name": "warp/reference/64/real_time", "run_name": "warp/reference/64/real_time",
     "run_type": "iteration", "repetitions": 3, "repetition_index": 0, "threads": 1,
     "iterations": 10, "real_time": 10.0, "cpu_time": 10.0, "time_unit": "ms",
     "items_per_second": 100.0},
    {"name": "warp/reference/64/real_time", "run_name": "warp/reference/64/real_time",
     "run_type": "iteration", "repetitions": 3, "repetition_index": 1, "threads": 1,
     "iterations": 10, "real_time": 12.5, "cpu_time": 12.5, "time_unit": "ms",
     "items_per_second": 80.0},
    {"name": "warp/reference/64/real_time", "run_name": "warp/reference/64/real_time",
     "run_type": "iteration", "repetitions": 3, "repetition_index": 2, "threads": 1,
     "iterations": 10, "real_time": 11.0, "cpu_time": 11.0, "time_unit": "ms",
     "items_per_second": 90.9},
    {"name": "warp/reference/64/real_time_mean", "run_name": "warp/reference/64/real_time",
     "run_type": "aggregate", "repetitions": 3, "threads": 1, "aggregate_name": "mean",
     "iterations": 3, "real_time": 11.2, "cpu_time": 11.2, "time_unit": "ms",
     "items_per_second": 90.3},
    {"name": "warp/reference/64/real_time_median", "run_name": "warp/reference/64/real_time",
     "run_type": "aggregate", "repetitions": 3, "threads": 1, "aggregate_name": "median",
     "iterations": 3, "real_time": 10.5, "cpu_time": 10.5, "time_unit": "ms",
     "items_per_second": 95.0},
    {"name": "warp/reference/64/real_time_stddev", "run_name": "warp/reference/64/real_time",
     "run_type": "aggregate", "repetitions": 3, "threads": 1, "aggregate_name": "stddev",
     "iterations": 3, "real_time": 1.0, "cpu_time": 1.0, "time_unit": "ms",
     "items_per_second": 10.0, "overruns": 0, "label": "a \"NaN\" in a string"},
    {"name": "warp/reference/64/real_time_cv", "run_name": "warp/reference/64/real_time",
     "run_type": "aggregate", "repetitions": 3, "threads": 1, "aggregate_name": "cv",
     "aggregate_unit": "percentage", "iterations": 3, "real_time": 0.09, "cpu_time": 0.09,
     "time_unit": "ms", "items_per_second": 0.1, "overruns": NaN, "spread": -Infinity},
    {"name": "warp/vulkan/64/real_time_median", "run_type": "aggregate", "repetitions": 3,
     "aggregate_name": "median", "iterations": 3, "real_time": 0.5, "cpu_time": 0.1,
     "time_unit": "ms", "items_per_second": 2000.0, "copy_fraction": 0.25},
    {"name": "warp/opencv/64/real_time", "run_type": "iteration", "iterations": 100,
     "real_time": 2.0, "cpu_time": 2.0, "time_unit": "ms", "items_per_second": 500.0},
    {"name": "device/copy/1048576", "run_type": "iteration", "iterations": 1000,
     "real_time": 3.0, "cpu_time": 1.0, "time_unit": "us", "bytes_per_second": 3.5e11,
     "copy_fraction": 1.0},
    {"name": "device/fma", "run_type": "iteration", "iterations": 1000, "real_time": 1.0,
     "cpu_time": 1.0, "time_unit": "ms", "items_per_second": 2.0e13, "fma_fraction": 0.95},
    {"name": "depth_stage/points/vulkan/sr2/real_time", "run_type": "iteration",
     "iterations": 100, "real_time": 250.0, "cpu_time": 10.0, "time_unit": "us"},
    {"name": "camera_path/vulkan/64", "run_type": "iteration", "error_occurred": true,
     "error_message": "no Vulkan device", "iterations": 0, "real_time": 0, "cpu_time": 0,
     "time_unit": "ns"}
  ]
})";

// A CPU run without repetitions or device context: two iterations of one name (their mean is
// used), no opencv variant.
const char* const kRunB = R"({
  "context": {"host_name": "hostB", "num_cpus": 2},
  "benchmarks": [
    {"name": "warp/reference/64/real_time", "run_type": "iteration", "iterations": 10,
     "real_time": 10.0, "cpu_time": 10.0, "time_unit": "ms", "items_per_second": 100.0},
    {"name": "warp/reference/64/real_time", "run_type": "iteration", "iterations": 10,
     "real_time": 9.0, "cpu_time": 9.0, "time_unit": "ms", "items_per_second": 110.0},
    {"name": "warp/vulkan/64/real_time", "run_type": "iteration", "iterations": 100,
     "real_time": 0.4, "cpu_time": 0.4, "time_unit": "ms", "items_per_second": 2500.0,
     "copy_fraction": 0.3},
    {"name": "depth_stage/points/vulkan/sr2/real_time", "run_type": "iteration",
     "iterations": 100, "real_time": 0.2, "cpu_time": 0.2, "time_unit": "ms"}
  ]
})";

std::vector<BenchRun> both_runs(const std::vector<std::string>& labels = {}) {
  std::vector<BenchRun> runs;
  for (const auto& [text, file] : {std::pair{kRunA, "dir/a.json"}, std::pair{kRunB, "b.json"}}) {
    auto run = parse_benchmark_json(text, file);
    EXPECT_TRUE(run.ok()) << run.message();
    if (run.ok()) runs.push_back(*run);
  }
  label_runs(runs, labels);
  return runs;
}

const BenchEntry* entry(const BenchRun& run, const std::string& name) {
  for (const BenchEntry& e : run.entries)
    if (e.name == name) return &e;
  return nullptr;
}

// A Markdown table read back: its header and rows of cells.
struct MdTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string at(const std::string& size, const std::string& variant,
                 const std::string& column) const {
    std::size_t c = 0;
    while (c < header.size() && header[c] != column) ++c;
    if (c == header.size()) return "<no column " + column + ">";
    for (const auto& row : rows)
      if (row.size() == header.size() && row[0] == size && row[1] == variant) return row[c];
    return "<no row " + size + " " + variant + ">";
  }
};

std::vector<std::string> md_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string inner = line.substr(2, line.size() - 4);  // without "| " and " |"
  for (std::size_t start = 0;;) {
    const std::size_t at = inner.find(" | ", start);
    cells.push_back(inner.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return cells;
    start = at + 3;
  }
}

// The first table after the heading `## name`.
MdTable md_table(const std::string& md, const std::string& name) {
  MdTable t;
  std::istringstream in(md.substr(std::min(md.size(), md.find("\n## " + name + "\n"))));
  std::string line;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0) {
      if (header_seen) break;
      continue;
    }
    if (line.rfind("| ---", 0) == 0) continue;
    if (!header_seen)
      t.header = md_cells(line), header_seen = true;
    else
      t.rows.push_back(md_cells(line));
  }
  return t;
}

// A cell's number, its SI prefix applied ("1.50 M" is 1.5e6; "21.1×" 21.1; "25.0 %" 25).
double md_number(const std::string& cell) {
  char* end = nullptr;
  double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str()) return std::nan("");
  while (*end == ' ') ++end;
  const std::string prefixes = "kMGTPE";
  if (const auto p = prefixes.find(*end); *end && p != std::string::npos)
    v *= std::pow(1000.0, double(p + 1));
  return v;
}

// Three significant digits: within half a unit of the third digit.
void expect_shown(const std::string& cell, double value) {
  const double shown = md_number(cell);
  EXPECT_NEAR(shown, value, std::fabs(value) * 5e-3) << "cell '" << cell << "'";
}

TEST(BenchReport, ReadsNamesResultsCountersAndFailures) {
  const std::vector<BenchRun> runs = both_runs();
  ASSERT_EQ(runs.size(), 2u);
  const BenchRun& a = runs[0];
  ASSERT_EQ(a.entries.size(), 6u);
  const BenchEntry* ref = entry(a, "warp/reference/64");
  ASSERT_NE(ref, nullptr);
  EXPECT_EQ(ref->family, "warp");
  EXPECT_EQ(ref->variant, "reference");
  EXPECT_EQ(ref->size, "64");
  EXPECT_EQ(ref->items_per_second, 95.0) << "the median aggregate, not the mean";
  EXPECT_EQ(ref->real_time, 10.5);
  EXPECT_EQ(ref->time_unit, "ms");
  EXPECT_EQ(ref->statistic, "median of 3");
  const BenchEntry* vk = entry(a, "warp/vulkan/64");  // named from "..._median" alone
  ASSERT_NE(vk, nullptr);
  EXPECT_EQ(vk->counters.at("copy_fraction"), 0.25);
  EXPECT_EQ(vk->counters.count("cpu_time"), 0u);
  const BenchEntry* stage = entry(a, "depth_stage/points/vulkan/sr2");
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(stage->variant, "points/vulkan");
  EXPECT_EQ(stage->size, "sr2");
  const BenchEntry* fma = entry(a, "device/fma");
  ASSERT_NE(fma, nullptr);
  EXPECT_EQ(fma->variant, "fma");
  EXPECT_EQ(fma->size, "");
  ASSERT_EQ(a.failures.size(), 1u);
  EXPECT_EQ(a.failures[0].name, "camera_path/vulkan/64");
  EXPECT_EQ(a.failures[0].message, "no Vulkan device");
  EXPECT_EQ(a.context.at("device"), "GPU A");
  EXPECT_EQ(a.context.at("num_cpus"), "16");
  EXPECT_EQ(a.context.count("caches"), 0u);
  EXPECT_EQ(a.context.at("note"), "a \"NaN\" in a string")
      << "NaN becomes null only outside strings";
  const BenchEntry* mean = entry(runs[1], "warp/reference/64");
  ASSERT_NE(mean, nullptr);
  EXPECT_DOUBLE_EQ(*mean->items_per_second, 105.0) << "the iterations' mean";
  EXPECT_DOUBLE_EQ(mean->real_time, 9.5);
  EXPECT_EQ(mean->statistic, "mean of 2");
  EXPECT_TRUE(runs[0].has_aggregates);
  EXPECT_FALSE(runs[1].has_aggregates);
}

TEST(BenchReport, SplitsNamesWithoutGoogleBenchmarksAdditions) {
  EXPECT_EQ(strip_benchmark_modifiers("warp/vulkan/64/real_time"), "warp/vulkan/64");
  EXPECT_EQ(strip_benchmark_modifiers("a/b/c/iterations:5/repeats:3/min_time:0.5/manual_time"),
            "a/b/c");
  const BenchNameParts t = split_benchmark_name("plan/astar/64/threads:4");
  EXPECT_EQ(t.family, "plan");
  EXPECT_EQ(t.variant, "astar threads:4");
  EXPECT_EQ(t.size, "64");
  const BenchNameParts one = split_benchmark_name("soak");
  EXPECT_EQ(one.family, "soak");
  EXPECT_EQ(one.variant, "");
}

TEST(BenchReport, LabelsRunsFromTheirContextOrTheGivenLabels) {
  std::vector<BenchRun> runs = both_runs();
  EXPECT_EQ(runs[0].label, "GPU A");
  EXPECT_EQ(runs[1].label, "hostB");
  runs = both_runs({"before"});
  EXPECT_EQ(runs[0].label, "before");
  EXPECT_EQ(runs[1].label, "hostB");
  runs = both_runs({"same", "same"});
  EXPECT_EQ(runs[0].label, "same (a.json)");
  EXPECT_EQ(runs[1].label, "same (b.json)");
  BenchRun cpu;
  cpu.file = "x/c.json";
  cpu.context = {{"device", "llvmpipe"}, {"lp_num_threads", "4"}};
  EXPECT_EQ(context_label(cpu), "llvmpipe, LP_NUM_THREADS=4");
  cpu.context = {{"device", "none"}, {"cpu", "CPU X"}, {"host_name", "h"}};
  EXPECT_EQ(context_label(cpu), "CPU X");
  cpu.context.clear();
  EXPECT_EQ(context_label(cpu), "c.json");
}

TEST(BenchReport, TablesHoldTheJsonFiguresAndTheSpeedups) {
  const std::vector<BenchRun> runs = both_runs();
  const std::vector<BenchTable> tables = build_bench_tables(runs);
  ASSERT_EQ(tables.size(), 3u);
  EXPECT_EQ(tables[0].family, "warp");
  EXPECT_EQ(tables[1].family, "device");
  EXPECT_EQ(tables[2].family, "depth_stage");
  const BenchTable& warp = tables[0];
  EXPECT_TRUE(warp.has_reference && warp.has_opencv && warp.has_copy_fraction);
  EXPECT_FALSE(warp.has_fma_fraction);
  ASSERT_EQ(warp.rows.size(), 3u);
  const BenchRow& vk = warp.rows[1];
  EXPECT_EQ(vk.variant, "vulkan");
  EXPECT_EQ(vk.unit, "items/s");
  ASSERT_EQ(vk.cells.size(), 2u);
  EXPECT_DOUBLE_EQ(*vk.cells[0].vs_reference, 2000.0 / 95.0);
  EXPECT_DOUBLE_EQ(*vk.cells[0].vs_opencv, 4.0);
  EXPECT_DOUBLE_EQ(*vk.cells[1].vs_reference, 2500.0 / 105.0);
  EXPECT_FALSE(vk.cells[1].vs_opencv.has_value()) << "run B has no opencv variant";
  const BenchRow& opencv = warp.rows[2];
  EXPECT_TRUE(opencv.cells[0].present);
  EXPECT_FALSE(opencv.cells[1].present);
  const BenchRow& stage = tables[2].rows[0];
  EXPECT_EQ(stage.unit, "runs/s");
  EXPECT_DOUBLE_EQ(stage.cells[0].throughput.value, 1.0 / 250e-6);
  EXPECT_DOUBLE_EQ(stage.cells[1].throughput.value, 1.0 / 0.2e-3);
}

TEST(BenchReport, TheMarkdownShowsTheJsonFiguresToThreeDigits) {
  const std::vector<BenchRun> runs = both_runs({"before", "after"});
  const std::string md = render_bench_report(runs, build_bench_tables(runs), {});
  const MdTable warp = md_table(md, "warp");
  ASSERT_EQ(warp.rows.size(), 3u) << md;
  expect_shown(warp.at("64", "reference", "before"), 95.0);
  expect_shown(warp.at("64", "reference", "after"), 105.0);
  expect_shown(warp.at("64", "vulkan", "before"), 2000.0);
  expect_shown(warp.at("64", "vulkan", "after"), 2500.0);
  expect_shown(warp.at("64", "opencv", "before"), 500.0);
  EXPECT_EQ(warp.at("64", "opencv", "after"), "—");
  expect_shown(warp.at("64", "vulkan", "before × ref"), 2000.0 / 95.0);
  expect_shown(warp.at("64", "vulkan", "after × ref"), 2500.0 / 105.0);
  expect_shown(warp.at("64", "vulkan", "before × opencv"), 4.0);
  expect_shown(warp.at("64", "opencv", "before × ref"), 500.0 / 95.0);
  expect_shown(warp.at("64", "reference", "before × ref"), 1.0);
  expect_shown(warp.at("64", "vulkan", "before % copy"), 25.0);
  expect_shown(warp.at("64", "vulkan", "after % copy"), 30.0);
  EXPECT_EQ(warp.at("64", "vulkan", "unit"), "items/s");
  EXPECT_EQ(warp.at("64", "vulkan", "before"), "2.00 k") << "three significant digits";
  const MdTable device = md_table(md, "device");
  expect_shown(device.at("1048576", "copy", "before"), 3.5e11);
  EXPECT_EQ(device.at("1048576", "copy", "unit"), "bytes/s");
  expect_shown(device.at("1048576", "copy", "before % copy"), 100.0);
  expect_shown(device.at("—", "fma", "before"), 2.0e13);
  expect_shown(device.at("—", "fma", "before % fma"), 95.0);
  const MdTable stage = md_table(md, "depth_stage");
  expect_shown(stage.at("sr2", "points/vulkan", "before"), 4000.0);
  expect_shown(stage.at("sr2", "points/vulkan", "after"), 5000.0);
  EXPECT_NE(md.find("camera_path/vulkan/64"), std::string::npos) << "the failure is listed";
  EXPECT_NE(md.find("no Vulkan device"), std::string::npos);
  EXPECT_NE(md.find("| before | a.json | median of 3; one run |"), std::string::npos) << md;
  EXPECT_EQ(md.find("compare.py"), std::string::npos) << "no comparison section unless asked";
  EXPECT_EQ(md.find("warp.png"), std::string::npos) << "no chart link for an undrawn chart";
}

TEST(BenchReport, TheReportLinksDrawnChartsAndQuotesTheComparison) {
  const std::vector<BenchRun> runs = both_runs();
  BenchReportNotes notes;
  notes.charts = {"warp"};
  notes.charts_note = "Some charts are missing: device.png: failed.";
  notes.comparison = "Benchmark  Time\n```\nwarp/vulkan/64  -0.2000\n";
  notes.comparison_note = "compare.py ran.";
  const std::string md = render_bench_report(runs, build_bench_tables(runs), notes);
  EXPECT_NE(md.find("](warp.png)"), std::string::npos);
  EXPECT_EQ(md.find("](device.png)"), std::string::npos);
  EXPECT_NE(md.find("device.png: failed"), std::string::npos);
  EXPECT_NE(md.find("````text\nBenchmark  Time\n```\nwarp/vulkan/64  -0.2000\n````"),
            std::string::npos)
      << "a fence longer than any run of backticks inside: " << md;
}

TEST(BenchReport, FormatsToThreeSignificantDigits) {
  EXPECT_EQ(format_significant(2.5), "2.50");
  EXPECT_EQ(format_significant(0.0123456), "0.0123");
  EXPECT_EQ(format_significant(12345), "12300");
  EXPECT_EQ(format_significant(99.96), "100");
  EXPECT_EQ(format_significant(2.5e7), "2.50e+07");
  EXPECT_EQ(format_significant(0), "0");
  EXPECT_EQ(format_rate(999.7), "1.00 k");
  EXPECT_EQ(format_rate(1.5e6), "1.50 M");
  EXPECT_EQ(format_rate(123), "123");
  EXPECT_EQ(format_rate(0.5), "0.500");
  EXPECT_EQ(format_rate(3.5e11), "350 G");
}

TEST(BenchReport, TheChartSeriesHasAGroupPerRowAndAValuePerRun) {
  const std::vector<BenchRun> runs = both_runs({"before", "after"});
  const std::vector<BenchTable> tables = build_bench_tables(runs);
  const nlohmann::json s = chart_series(tables[0], runs);
  ASSERT_EQ(s["groups"].size(), 3u);
  EXPECT_EQ(s["groups"][1], "vulkan\n64");
  ASSERT_EQ(s["runs"].size(), 2u);
  EXPECT_EQ(s["runs"][0]["label"], "before");
  EXPECT_EQ(s["runs"][0]["values"][1].get<double>(), 2000.0);
  EXPECT_TRUE(s["runs"][1]["values"][2].is_null()) << "no opencv in run B";
  EXPECT_NE(s["ylabel"].get<std::string>().find("items/s"), std::string::npos);
  EXPECT_FALSE(s["title"].get<std::string>().empty());
  // The device family mixes units: each group says its own.
  const nlohmann::json d = chart_series(tables[1], runs);
  EXPECT_NE(d["groups"][0].get<std::string>().find("bytes/s"), std::string::npos);
  EXPECT_EQ(chart_file_name("depth stage/x"), "depth_stage_x.png");
}

TEST(BenchReport, BadJsonIsAnErrorThatNamesTheFile) {
  for (const char* text :
       {"not json", "{\"context\": {}}", "[1, 2]", "{\"benchmarks\": [{\"name\": \"a/b/c\"}]}",
        "{\"benchmarks\": [{\"name\": \"a/b/c\", \"real_time\": 1, "
        "\"time_unit\": \"fortnights\"}]}"}) {
    SCOPED_TRACE(text);
    const auto run = parse_benchmark_json(text, "bad.json");
    ASSERT_FALSE(run.ok());
    EXPECT_EQ(run.message().rfind("bad.json: ", 0), 0u) << run.message();
  }
}

TEST(BenchReport, StripsAnsiColours) {
  EXPECT_EQ(strip_ansi("\x1b[92mBM_Two   \x1b[0m\x1b[96m -0.2222\x1b[0m"), "BM_Two    -0.2222");
}

// End to end on the binary.

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The distinct colours in a picture, and how many pixels have matplotlib's first two bar colours
// (tab10's blue and orange: the first and the second run). A bar covers thousands of pixels, the
// run's patch in the legend a hundred or two.
struct Colours {
  std::size_t distinct = 0, first_run = 0, second_run = 0;
};
constexpr std::size_t kBarPixels = 1000;
Colours colours_of(const cv::Mat& bgr) {
  std::set<std::uint32_t> seen;
  Colours c;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const std::uint32_t rgb = std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0];
      seen.insert(rgb);
      c.first_run += rgb == 0x1f77b4;
      c.second_run += rgb == 0xff7f0e;
    }
  c.distinct = seen.size();
  return c;
}

TEST(CliBenchReport, WritesTheReportAndAChartPerFamily) {
  test::TempDir tmp("bench_report");
  write_file(tmp / "a.json", kRunA);
  write_file(tmp / "b.json", kRunB);
  const std::string out = tmp / "report";
  const auto [code, output] =
      run_stepmap("bench report " + (tmp / "a.json") + " " + (tmp / "b.json") + " --out " + out +
                  " --label before --label after");
  const std::string md = slurp(out + "/report.md");
  ASSERT_FALSE(md.empty()) << "report.md is written even without the charts: " << output;
  EXPECT_TRUE(has(md, "| before | a.json |")) << md;
  expect_shown(md_table(md, "warp").at("64", "vulkan", "after"), 2500.0);
  EXPECT_TRUE(has(md, "## Before and after")) << "two files: the comparison or why not";
  if (fs::exists("/usr/share/benchmark/compare.py")) {
    EXPECT_TRUE(has(md, "compare.py")) << md;
  }
  if (code == 3 && has(output, "python3-matplotlib")) {
    if (std::getenv("CI") || std::getenv("STEPMAP_REQUIRE_VULKAN"))
      FAIL() << "matplotlib is missing where the charts are required: " << output;
    GTEST_SKIP() << "no matplotlib (Debian python3-matplotlib): charts not checked: " << output;
  }
  ASSERT_EQ(code, 0) << output;
  EXPECT_TRUE(has(output, "3 families, 3 charts")) << output;
  for (const std::string family : {"warp", "device", "depth_stage"}) {
    SCOPED_TRACE(family);
    EXPECT_TRUE(has(md, "](" + family + ".png)")) << md;
    const cv::Mat png = cv::imread(out + "/" + family + ".png", cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << "not a decodable PNG";
    EXPECT_GT(png.cols, 200);
    EXPECT_GT(png.rows, 200);
    const Colours c = colours_of(png);
    EXPECT_GT(c.distinct, 8u) << "a blank picture";
    EXPECT_GT(c.first_run, kBarPixels) << "no bar in the first run's colour";
    if (family == "device") {
      EXPECT_LT(c.second_run, kBarPixels) << "a bar for the second run, which has no device/";
      EXPECT_GT(c.second_run, 0u) << "the legend names the second run in its colour";
    } else {
      EXPECT_GT(c.second_run, kBarPixels) << "no bar in the second run's colour";
    }
  }
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_FALSE(has(name, "partial") || has(name, "series")) << "a scratch file left: " << name;
  }
}

TEST(CliBenchReport, WithoutTheChartScriptWritesTheReportAndFailsAsTheEnvironment) {
  test::TempDir tmp("bench_report_noscript");
  write_file(tmp / "a.json", kRunA);
  const std::string out = tmp / "report";
  ::setenv("STEPMAP_SHARE_DIR", tmp.path.c_str(), 1);  // a folder without bench_chart.py
  const auto [code, output] = run_stepmap("bench report " + (tmp / "a.json") + " --out " + out);
  ::unsetenv("STEPMAP_SHARE_DIR");
  EXPECT_EQ(code, 3) << output;
  EXPECT_TRUE(has(output, "bench_chart.py")) << output;
  const std::string md = slurp(out + "/report.md");
  EXPECT_TRUE(has(md, "bench_chart.py")) << "the report says why it has no charts: " << md;
  EXPECT_TRUE(has(md, "## warp")) << md;
  EXPECT_FALSE(fs::exists(out + "/warp.png"));
}

TEST(CliBenchReport, BadInputIsAUsageErrorThatNamesTheFileAndWritesNothing) {
  test::TempDir tmp("bench_report_bad");
  write_file(tmp / "good.json", kRunB);
  write_file(tmp / "bad.json", "{\"benchmarks\": [");
  write_file(tmp / "other.json", "{\"results\": []}");
  const std::string out = tmp / "report";
  struct Case {
    std::string file, says;
  };
  for (const Case& c :
       {Case{tmp / "missing.json", "no such file"}, Case{tmp / "bad.json", "not valid JSON"},
        Case{tmp / "other.json", "\"benchmarks\""}}) {
    SCOPED_TRACE(c.file);
    const auto [code, output] =
        run_stepmap("bench report " + (tmp / "good.json") + " " + c.file + " --out " + out);
    EXPECT_EQ(code, 2) << output;
    EXPECT_TRUE(has(output, c.file)) << output;
    EXPECT_TRUE(has(output, c.says)) << output;
    EXPECT_FALSE(fs::exists(out)) << "nothing written";
  }
  const auto [code, output] =
      run_stepmap("bench report " + (tmp / "good.json") + " --out " + out + " --label x --label y");
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(has(output, "--label")) << output;
  EXPECT_FALSE(fs::exists(out));
  std::size_t left = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path)) ++left;
  EXPECT_EQ(left, 3u) << "no temporary folder left beside the inputs";
}

}  // namespace
}  // namespace stepmap
