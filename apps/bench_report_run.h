#pragma once
// `stepmap bench report`'s running: reads the Google Benchmark JSON files, has apps/bench_chart.py
// draw a chart per family, has Google Benchmark's compare.py compare two files, and writes
// report.md and the charts into the output folder (apps/output_folder.h). The decisions are
// apps/bench_report.h's; this file does the reading, the programs and the writing.
//
// Bad input (a file that cannot be read, is not JSON or not Google Benchmark output, more labels
// than files, an unusable --out) is found before anything is written: exit 2, no folder. A missing
// python3, matplotlib (Debian python3-matplotlib) or chart script, or a chart that fails, still
// leaves report.md (saying why the charts are missing) and exits 3. A missing compare.py or SciPy
// only leaves a note in report.md in place of the comparison.
#include <string>
#include <vector>

namespace stepmap::apps {

struct BenchReportOptions {
  std::vector<std::string> files;   // Google Benchmark JSON, one run each
  std::vector<std::string> labels;  // the first runs' labels, in file order
  std::string out;                  // the output folder
};

// The exit code (apps/exit_codes.h).
int run_bench_report(const BenchReportOptions& options);

}  // namespace stepmap::apps
