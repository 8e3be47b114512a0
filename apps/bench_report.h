#pragma once
// What `stepmap bench report` decides, as pure functions of their inputs: a Google Benchmark JSON
// text read into plain structs (one BenchRun per file), the runs' results arranged as one table per
// benchmark family, the tables rendered as Markdown, and each family's chart as the series that
// apps/bench_chart.py draws. Nothing here reads or writes a file or runs a program
// (apps/bench_report_run.h does), so the same inputs give the same report, byte for byte.
//
// Names follow stepmap_bench's scheme (bench/bench_main.cpp), `<family>/<variant>/<size>`: the
// first part is the family, the last the size, the parts between the variant. Google Benchmark's
// own additions (`/real_time`, `/iterations:N`, ..., and the aggregates' `_median`, `_mean`) are
// taken off first; `/threads:N` stays, as part of the variant. A result is the median aggregate
// when the file has one, else the mean of the name's iterations, else its mean aggregate.
// Throughput is items/s when the benchmark counts items, else bytes/s, else runs/s (one over the
// real time), so the higher the better throughout. Every figure is printed to kReportDigits
// significant digits.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap::apps {

inline constexpr int kReportDigits = 3;

// One benchmark's result in one file.
struct BenchEntry {
  std::string name;                   // the name with Google Benchmark's additions taken off
  std::string family, variant, size;  // its parts ("" where the name has too few)
  double real_time = 0;               // per iteration, in time_unit
  std::string time_unit = "ns";       // ns, us, ms or s
  std::optional<double> items_per_second, bytes_per_second;
  std::map<std::string, double> counters;  // the user counters (copy_fraction, gpu_ms, ...)
  std::string statistic;                   // "median of 5", "mean of 3", "one run", "mean"
};

// A benchmark that reported an error or skipped itself (a missing device, a failed check).
struct BenchFailure {
  std::string name, message;
};

// One input file.
struct BenchRun {
  std::string file;                            // the path as given
  std::string label;                           // its name in the tables and charts (label_runs)
  std::map<std::string, std::string> context;  // "context"'s scalar values, as text
  std::vector<BenchEntry> entries;             // one per name, in the file's order
  std::vector<BenchFailure> failures;          // one per name, in the file's order
  bool has_aggregates = false;                 // the file was written with repetitions
};

// `text` as Google Benchmark's JSON output. Errors name `file`: not JSON, no "benchmarks" array,
// a benchmark without a name or a real time, an unknown time unit. The label is left empty.
Result<BenchRun> parse_benchmark_json(std::string_view text, const std::string& file);

// A name without Google Benchmark's additions (`/real_time`, `/manual_time`, `/process_time`,
// `/iterations:N`, `/repeats:N`, `/min_time:T`, `/min_warmup_time:T`).
std::string strip_benchmark_modifiers(const std::string& name);

struct BenchNameParts {
  std::string family, variant, size;
};
// First part, middle parts (joined by '/', `threads:N` last), last part. Two parts give a family
// and a variant (`device/upload`), one a family alone.
BenchNameParts split_benchmark_name(const std::string& name);

// A run's label from its context (stepmap_bench's device, lp_num_threads and cpu, Google
// Benchmark's host_name): the device, with `, LP_NUM_THREADS=N` when that is set; else (no
// device, or "none") the CPU, else the host name, else the file's name.
std::string context_label(const BenchRun& run);

// Labels every run: labels[i] for the i-th run where given, else its context label. Labels two
// runs would share get the file's name added (and then the run's place), so each is unique.
void label_runs(std::vector<BenchRun>& runs, const std::vector<std::string>& labels);

struct Throughput {
  double value = 0;  // per second
  std::string unit;  // "items/s", "bytes/s" or "runs/s"
};
Throughput entry_throughput(const BenchEntry& e);

// How many times faster `a` is than `b` (same family and size, so the same work): the ratio of
// their throughputs when both are in one unit, else of their real times; nullopt when either is
// not positive.
std::optional<double> speedup(const BenchEntry& a, const BenchEntry& b);

// One run's figures in a row; `present` is false when the run has no such benchmark.
struct BenchCell {
  bool present = false;
  Throughput throughput;
  std::optional<double> copy_fraction, fma_fraction;  // of the device's limit, 0..1
  std::optional<double> vs_reference, vs_opencv;      // speedup over that run's own variant
};
struct BenchRow {
  std::string size, variant;
  std::string unit;              // the throughput unit of the row's first present cell
  std::vector<BenchCell> cells;  // one per run, in the runs' order
};
// A family's rows: sizes in the order the files first give them, variants likewise within a size.
// The flags say which columns any row fills.
struct BenchTable {
  std::string family;
  std::vector<BenchRow> rows;
  bool has_copy_fraction = false, has_fma_fraction = false;
  bool has_reference = false, has_opencv = false;
};
// Families in the order the files first give them.
std::vector<BenchTable> build_bench_tables(const std::vector<BenchRun>& runs);

// `v` to `digits` significant digits ("2.50", "0.0123", "12300"; "1.23e+07" from a million up or
// below a thousandth).
std::string format_significant(double v, int digits = kReportDigits);
// A rate with an SI prefix, to kReportDigits significant digits: "1.23 G", "456 k", "0.500".
std::string format_rate(double per_second);

// What the report says beside the tables; apps/bench_report_run.cpp fills it as it goes.
struct BenchReportNotes {
  std::set<std::string> charts;           // families whose chart was drawn
  std::string charts_note;                // why some or all charts are missing; "" when none is
  std::optional<std::string> comparison;  // compare.py's output, when it ran
  std::string comparison_note;            // why there is no comparison; "" when not asked for
};

// report.md: the runs, how to read the tables, a section per family (its chart, when drawn, and
// its table), the benchmarks that failed, and the comparison section when notes ask for one.
std::string render_bench_report(const std::vector<BenchRun>& runs,
                                const std::vector<BenchTable>& tables,
                                const BenchReportNotes& notes);

// `<family>.png`, with characters other than letters, digits, '-', '_' and '.' as '_'.
std::string chart_file_name(const std::string& family);

// What apps/bench_chart.py reads: {"title", "xlabel", "ylabel", "groups": [label per row],
// "runs": [{"label", "values": [throughput per row, null where absent]}]}.
nlohmann::json chart_series(const BenchTable& table, const std::vector<BenchRun>& runs);

// `text` without ANSI escape sequences (colours, cursor moves).
std::string strip_ansi(std::string_view text);

}  // namespace stepmap::apps
