#include "stepmap/apps/bench_report_run.h"

#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "stepmap/apps/bench_report.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/apps/python_charts.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// A benchmark JSON file is kilobytes to a few megabytes; the cap only stops a wrong file.
constexpr std::uint64_t kMaxBenchJsonBytes = std::uint64_t{64} << 20;
// Where Debian's libbenchmark-tools installs Google Benchmark's compare.py.
constexpr const char* kComparePy = "/usr/share/benchmark/compare.py";

// Draws every family's chart into the folder: the families drawn go into notes.charts, why any
// is missing into notes.charts_note. False when one is missing.
bool draw_family_charts(const OutputFolder& folder, const std::vector<BenchTable>& tables,
                        const std::vector<BenchRun>& runs, BenchReportNotes& notes) {
  const Result<ChartTools> tools = find_chart_tools("bench_chart.py");
  if (!tools) {
    notes.charts_note = "No charts: " + tools.message() + ".";
    return false;
  }
  // One run of the script per family, so that one family's failure leaves the others drawn.
  std::string failures;
  for (const BenchTable& t : tables) {
    const std::vector<std::string> failed = draw_charts(
        *tools, {ChartJob{chart_series(t, runs), folder.file(chart_file_name(t.family))}});
    if (failed.empty())
      notes.charts.insert(t.family);
    else
      failures += (failures.empty() ? "" : "; ") + failed.front();
  }
  if (!failures.empty())
    notes.charts_note =
        (notes.charts.empty() ? "No charts: " : "Some charts are missing: ") + failures + ".";
  return failures.empty();
}

// Google Benchmark's compare.py on two files (before, after): its table of relative changes and,
// with repetitions, its Mann-Whitney U test. Leaves a note instead when it cannot run.
void compare_runs(const std::vector<BenchRun>& runs, BenchReportNotes& notes) {
  if (runs.size() != 2) {
    if (runs.size() > 2)
      notes.comparison_note = "Not run: compare.py compares two files (before and after).";
    return;
  }
  if (!fs::is_regular_file(kComparePy)) {
    notes.comparison_note =
        std::string("Not run: Google Benchmark's compare.py is not installed ") +
        "(the Debian package libbenchmark-tools puts it at " + kComparePy + ").";
    return;
  }
  std::string why_not;
  const std::optional<std::string> python = python_with("scipy", why_not);
  if (!python) {
    notes.comparison_note = std::string("Not run: ") + kComparePy +
                            " needs SciPy for its U test (the Debian package python3-scipy); " +
                            why_not + ".";
    return;
  }
  // With repetitions in both, its aggregates (and the U test, which still uses every repetition)
  // say what the repetitions' own rows would; without, those rows are all there is.
  std::vector<std::string> args = {*python, kComparePy, "--no-color"};
  if (runs[0].has_aggregates && runs[1].has_aggregates) args.push_back("--display_aggregates_only");
  for (const std::string& a : {std::string("benchmarks"), runs[0].file, runs[1].file})
    args.push_back(a);
  const ProgramRun r = run_program(args);
  notes.comparison = strip_ansi(r.output);
  const std::string how = "`compare.py benchmarks` with " + runs[0].label + " as the old run and " +
                          runs[1].label +
                          " as the new: the relative change of the time (negative is faster); "
                          "with repetitions, the `_pvalue` rows are its Mann-Whitney U test "
                          "(it asks for 9 or more repetitions for a reliable one).";
  notes.comparison_note =
      r.code == 0 ? how : "compare.py failed (exit " + std::to_string(r.code) + "); its output:";
}

Result<std::vector<BenchRun>> read_runs(const BenchReportOptions& o) {
  std::vector<BenchRun> runs;
  for (const std::string& file : o.files) {
    const Result<std::string> text = read_text_file(file, kMaxBenchJsonBytes);
    if (!text) return text.error();
    Result<BenchRun> run = parse_benchmark_json(*text, file);
    if (!run) return run.error();
    runs.push_back(std::move(*run));
  }
  label_runs(runs, o.labels);
  return runs;
}

}  // namespace

int run_bench_report(const BenchReportOptions& o) {
  if (o.files.empty()) {
    spdlog::error("bench report: give one or more Google Benchmark JSON files");
    return kExitUsage;
  }
  if (o.labels.size() > o.files.size()) {
    spdlog::error("bench report: {} --label for {} files (one label per file, in file order)",
                  o.labels.size(), o.files.size());
    return kExitUsage;
  }
  const Result<std::vector<BenchRun>> runs = read_runs(o);
  if (!runs) {
    spdlog::error("{}", runs.message());
    return kExitUsage;
  }
  const std::vector<BenchTable> tables = build_bench_tables(*runs);
  if (tables.empty()) {
    std::size_t failed = 0;
    for (const BenchRun& run : *runs) failed += run.failures.size();
    spdlog::error("bench report: no benchmark results in the files ({} failed or skipped)", failed);
    return kExitUsage;
  }
  Result<OutputFolder> folder = OutputFolder::create(o.out);
  if (!folder) {
    spdlog::error("{}", folder.message());
    return kExitUsage;
  }
  BenchReportNotes notes;
  const bool charts_drawn = draw_family_charts(*folder, tables, *runs, notes);
  compare_runs(*runs, notes);
  Status written =
      write_text_atomically(folder->file("report.md"), render_bench_report(*runs, tables, notes));
  if (written) written = folder->commit();
  if (!written) {
    spdlog::error("{}", written.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s: %zu families, %zu charts\n",
              (folder->final_path() / "report.md").string().c_str(), tables.size(),
              notes.charts.size());
  if (!charts_drawn) {
    spdlog::error("bench report: {}", notes.charts_note);
    return kExitEnvironment;
  }
  return kExitOk;
}

}  // namespace stepmap::apps
