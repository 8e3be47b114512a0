// The Markdown of `stepmap bench report` (apps/bench_report.h): number formats, the runs, each
// family's table, the failures and the comparison.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "stepmap/apps/bench_report.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

template <class T>
void add_unique(std::vector<T>& list, const T& value) {
  if (std::find(list.begin(), list.end(), value) == list.end()) list.push_back(value);
}

}  // namespace

std::string format_significant(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  const double a = std::fabs(std::strtod(buf, nullptr));
  if (a >= 1e6 || a < 1e-3) return buf;
  const int exponent = std::atoi(std::strchr(buf, 'e') + 1);
  const int decimals = std::max(0, digits - 1 - exponent);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, decimals > 0 ? v : std::strtod(buf, nullptr));
  return buf;
}

std::string format_rate(double per_second) {
  static const char* const kPrefixes[] = {"", " k", " M", " G", " T", " P", " E"};
  if (!std::isfinite(per_second) || per_second <= 0) return format_significant(per_second);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", kReportDigits - 1, per_second);
  const int exponent = std::atoi(std::strchr(buf, 'e') + 1);
  const int step = std::clamp(exponent / 3, 0, 6);
  if (exponent < 0) return format_significant(per_second);
  return format_significant(std::strtod(buf, nullptr) / std::pow(1000.0, step)) + kPrefixes[step];
}

namespace {

// A table cell: '|' escaped, line breaks as spaces, "—" for nothing.
std::string cell_text(const std::string& text) {
  std::string out;
  for (const char ch : text)
    out += ch == '|'                  ? std::string("\\|")
           : ch == '\n' || ch == '\r' ? std::string(" ")
                                      : std::string(1, ch);
  return out.empty() ? "—" : out;
}

std::string table_line(const std::vector<std::string>& cells) {
  std::string line = "|";
  for (const std::string& c : cells) line += " " + cell_text(c) + " |";
  return line + "\n";
}

std::string separator_line(std::size_t columns) {
  std::string line = "|";
  for (std::size_t i = 0; i < columns; ++i) line += " --- |";
  return line + "\n";
}

std::string optional_text(const std::optional<double>& v, double scale, const char* suffix) {
  return v ? format_significant(*v * scale) + suffix : std::string();
}

// The statistics a run's results are, e.g. "median of 5" or "median of 5; one run".
std::string run_statistics(const BenchRun& run) {
  std::vector<std::string> seen;
  for (const BenchEntry& e : run.entries) add_unique(seen, e.statistic);
  std::string text;
  for (const std::string& s : seen) text += (text.empty() ? "" : "; ") + s;
  return text;
}

std::string render_runs(const std::vector<BenchRun>& runs) {
  // Context keys and their titles: a column for each that some run has.
  // clang-format off
  static const char* const kColumns[][2] = {
      {"device", "device"}, {"device_type", "device type"}, {"driver", "driver"},
      {"vulkan_api", "Vulkan"}, {"lp_num_threads", "LP_NUM_THREADS"}, {"cpu", "CPU"},
      {"host_name", "host"}, {"date", "date"}, {"library_build_type", "libbenchmark build"}};
  // clang-format on
  std::vector<std::string> shown;
  for (const auto& c : kColumns)
    for (const BenchRun& run : runs)
      if (run.context.count(c[0])) add_unique(shown, std::string(c[0]));
  std::vector<std::string> header = {"run", "file", "statistic"};
  for (const std::string& key : shown)
    for (const auto& c : kColumns)
      if (key == c[0]) header.push_back(c[1]);
  std::string md = "## Runs\n\n" + table_line(header) + separator_line(header.size());
  for (const BenchRun& run : runs) {
    std::vector<std::string> line = {run.label, fs::path(run.file).filename().string(),
                                     run_statistics(run)};
    for (const std::string& key : shown) {
      const auto it = run.context.find(key);
      line.push_back(it == run.context.end() ? "" : it->second);
    }
    md += table_line(line);
  }
  return md + "\n";
}

std::string render_table(const BenchTable& t, const std::vector<BenchRun>& runs) {
  std::vector<std::string> header = {"size", "variant", "unit"};
  for (const BenchRun& run : runs) {
    header.push_back(run.label);
    if (t.has_copy_fraction) header.push_back(run.label + " % copy");
    if (t.has_fma_fraction) header.push_back(run.label + " % fma");
    if (t.has_reference) header.push_back(run.label + " × ref");
    if (t.has_opencv) header.push_back(run.label + " × opencv");
  }
  std::string md = table_line(header) + separator_line(header.size());
  for (const BenchRow& row : t.rows) {
    std::vector<std::string> line = {row.size, row.variant, row.unit};
    for (const BenchCell& c : row.cells) {
      std::string rate;
      if (c.present) rate = format_rate(c.throughput.value);
      if (c.present && c.throughput.unit != row.unit) rate += " " + c.throughput.unit;
      line.push_back(rate);
      if (t.has_copy_fraction) line.push_back(optional_text(c.copy_fraction, 100, " %"));
      if (t.has_fma_fraction) line.push_back(optional_text(c.fma_fraction, 100, " %"));
      if (t.has_reference) line.push_back(optional_text(c.vs_reference, 1, "×"));
      if (t.has_opencv) line.push_back(optional_text(c.vs_opencv, 1, "×"));
    }
    md += table_line(line);
  }
  return md;
}

std::string fenced(const std::string& text) {
  std::string fence = "```";
  while (text.find(fence) != std::string::npos) fence += '`';
  std::string body = text;
  if (!body.empty() && body.back() != '\n') body += '\n';
  return fence + "text\n" + body + fence + "\n";
}

std::string render_failures(const std::vector<BenchRun>& runs) {
  std::string md;
  for (const BenchRun& run : runs)
    for (const BenchFailure& f : run.failures)
      md += "- " + run.label + ": `" + f.name + "`" +
            (f.message.empty() ? "" : ": " + cell_text(f.message)) + "\n";
  return md.empty() ? md : "## Failed or skipped benchmarks\n\n" + md + "\n";
}

std::string how_to_read() {
  return "Each cell is one run's result: the median of its repetitions when the file has them, "
         "else the mean of its iterations (the runs table says which). Throughput is in the "
         "row's unit: items/s when the benchmark counts items, else bytes/s, else runs/s (one "
         "over the real time); higher is faster. Figures have " +
         std::to_string(kReportDigits) +
         " significant digits, with SI prefixes (k = 10^3, M = 10^6, G = 10^9, T = 10^12). "
         "`% copy` and `% fma` are the copy_fraction and fma_fraction counters: the share of the "
         "device's measured limit (the `device` family) the benchmark reaches. `× ref` and "
         "`× opencv` are the speed-up over the `reference` (CPU) and `opencv` variants of the "
         "same family and size in the same run.\n\n";
}

}  // namespace

std::string render_bench_report(const std::vector<BenchRun>& runs,
                                const std::vector<BenchTable>& tables,
                                const BenchReportNotes& notes) {
  std::string md = "# Benchmark report\n\n" + render_runs(runs) + how_to_read();
  if (!notes.charts_note.empty()) md += "> " + notes.charts_note + "\n\n";
  for (const BenchTable& t : tables) {
    md += "## " + t.family + "\n\n";
    if (notes.charts.count(t.family))
      md += "![" + t.family + ": throughput per variant and size](" + chart_file_name(t.family) +
            ")\n\n";
    md += render_table(t, runs) + "\n";
  }
  md += render_failures(runs);
  if (notes.comparison || !notes.comparison_note.empty()) {
    md += "## Before and after: Google Benchmark's compare.py\n\n";
    if (!notes.comparison_note.empty()) md += notes.comparison_note + "\n\n";
    if (notes.comparison) md += fenced(*notes.comparison) + "\n";
  }
  return md;
}

}  // namespace stepmap::apps
