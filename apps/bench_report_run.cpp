#include "stepmap/apps/bench_report_run.h"

#include "stepmap/apps/share_files.h"

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include "stepmap/apps/bench_report.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

extern char** environ;

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// A benchmark JSON file is kilobytes to a few megabytes; the cap only stops a wrong file.
constexpr std::uint64_t kMaxBenchJsonBytes = std::uint64_t{64} << 20;
// Where Debian's libbenchmark-tools installs Google Benchmark's compare.py.
constexpr const char* kComparePy = "/usr/share/benchmark/compare.py";
// What a program may print into the report and the messages; the rest is drained unread.
constexpr std::size_t kMaxProgramOutput = std::size_t{1} << 20;

struct ProgramRun {
  int code = -1;       // the exit status; 127 when it could not be started, -1 when killed
  std::string output;  // standard output and standard error, interleaved
};

// Runs `args` (args[0] looked up on PATH), standard input from /dev/null, and waits for it.
ProgramRun run_program(const std::vector<std::string>& args) {
  ProgramRun run;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    run.output = std::string("cannot make a pipe: ") + std::strerror(errno);
    return run;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int err = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (err != 0) {
    ::close(fds[0]);
    run.code = 127;
    run.output = args[0] + ": " + std::strerror(err);
    return run;
  }
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (run.output.size() < kMaxProgramOutput) run.output.append(buf, std::size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// The last non-empty line of a program's output (a Python traceback's is the error).
std::string last_line(const std::string& output) {
  std::size_t end = output.find_last_not_of(" \n\r\t");
  if (end == std::string::npos) return "no output";
  const std::size_t start = output.rfind('\n', end);
  return output.substr(start == std::string::npos ? 0 : start + 1,
                       end + 1 - (start == std::string::npos ? 0 : start + 1));
}

// bench_chart.py, installed under share/stepmap (apps/share_files.h).
Result<std::string> find_chart_script() {
  auto p = find_shared("bench_chart.py", "apps/bench_chart.py");
  if (!p) return make_error("the chart script: " + p.message());
  return p->string();
}

// A python3 that can import `module`: Debian's own (/usr/bin/python3, where python3-matplotlib
// and python3-scipy install), else the first python3 on PATH. `why_not` says what each gave.
std::optional<std::string> python_with(const std::string& module, std::string& why_not) {
  std::vector<std::string> candidates;
  if (fs::exists("/usr/bin/python3")) candidates.push_back("/usr/bin/python3");
  candidates.push_back("python3");
  for (const std::string& python : candidates) {
    const ProgramRun r = run_program({python, "-c", "import " + module});
    if (r.code == 0) return python;
    why_not += (why_not.empty() ? "" : "; ") + python + ": " +
               (r.code == 127 ? std::string("not found") : last_line(r.output));
  }
  return std::nullopt;
}

// Draws one chart: the series to a scratch file in the folder, the PNG through a temporary.
Status draw_chart(const std::string& python, const std::string& script, const OutputFolder& folder,
                  const BenchTable& table, const std::vector<BenchRun>& runs) {
  const std::string name = chart_file_name(table.family);
  const std::string series = folder.file(".chart-series.json");
  STEPMAP_TRY(write_text_atomically(series, chart_series(table, runs).dump(1)));
  Status drawn = write_atomically(folder.file(name), [&](const std::string& temporary) -> Status {
    const ProgramRun r = run_program({python, script, series, temporary});
    if (r.code != 0)
      return make_error(name + ": bench_chart.py failed (exit " + std::to_string(r.code) +
                        "): " + last_line(r.output));
    if (!fs::is_regular_file(temporary)) return make_error(name + ": bench_chart.py wrote nothing");
    return ok_status();
  });
  std::error_code ec;
  fs::remove(series, ec);
  return drawn;
}

// Draws every family's chart into the folder: the families drawn go into notes.charts, why any
// is missing into notes.charts_note. False when one is missing.
bool draw_charts(const OutputFolder& folder, const std::vector<BenchTable>& tables,
                 const std::vector<BenchRun>& runs, BenchReportNotes& notes) {
  const Result<std::string> script = find_chart_script();
  if (!script) {
    notes.charts_note = "No charts: " + script.message() + ".";
    return false;
  }
  std::string why_not;
  const std::optional<std::string> python = python_with("matplotlib", why_not);
  if (!python) {
    notes.charts_note =
        "No charts: they need python3 with matplotlib (the Debian package python3-matplotlib); " +
        why_not + ".";
    return false;
  }
  std::string failures;
  for (const BenchTable& t : tables) {
    const Status drawn = draw_chart(*python, *script, folder, t, runs);
    if (drawn)
      notes.charts.insert(t.family);
    else
      failures += (failures.empty() ? "" : "; ") + drawn.message();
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
  const bool charts_drawn = draw_charts(*folder, tables, *runs, notes);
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
