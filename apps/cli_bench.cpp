// `stepmap bench report`: its options; the work is apps/bench_report_run.cpp's.
#include <memory>

#include "stepmap/apps/bench_report_run.h"
#include "stepmap/apps/cli.h"

namespace stepmap::apps {

void add_bench_commands(CLI::App& app, Commands& commands) {
  auto* bench = app.add_subcommand("bench", "Reports on stepmap_bench's results");
  bench->require_subcommand(1);

  auto report = std::make_shared<BenchReportOptions>();
  auto* report_cmd = bench->add_subcommand(
      "report",
      "Tables and charts of Google Benchmark JSON files (stepmap_bench --benchmark_out=F "
      "--benchmark_out_format=json), one run per file: several devices, or before and after a "
      "change (two files also get compare.py's U test, from Debian's libbenchmark-tools)");
  report_cmd->add_option("files", report->files, "Google Benchmark JSON files, one run each")
      ->required();
  report_cmd->add_option("--out", report->out, "Output folder: report.md and <family>.png")
      ->required();
  // One value per --label, so that a file after it stays a file.
  report_cmd
      ->add_option("--label", report->labels,
                   "A run's name in the tables and charts, in file order (repeatable; default: "
                   "the device, else the CPU, host or file name)")
      ->allow_extra_args(false);
  report_cmd->footer(
      "Exit codes: 0 done; 2 a file that cannot be read, is not JSON or not Google Benchmark "
      "output (nothing is written); 3 python3 or matplotlib (Debian package python3-matplotlib) "
      "missing, or a chart failed: report.md is still written, without those charts, and says "
      "why.\nThe charts are drawn by bench_chart.py from $STEPMAP_SHARE_DIR, else from "
      "<prefix>/share/stepmap beside the installed program, else from the source tree.");
  commands.add(report_cmd, [report] { return run_bench_report(*report); });
}

}  // namespace stepmap::apps
