#include "stepmap/apps/bench_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

template <class T>
void add_unique(std::vector<T>& list, const T& value) {
  if (std::find(list.begin(), list.end(), value) == list.end()) list.push_back(value);
}

std::optional<double> number_at(const json& b, const char* key) {
  const auto it = b.find(key);
  if (it == b.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::string text_at(const json& b, const char* key) {
  const auto it = b.find(key);
  return it != b.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool flag_at(const json& b, const char* key) {
  const auto it = b.find(key);
  return it != b.end() && it->is_boolean() && it->get<bool>();
}

// The keys Google Benchmark writes itself; every other number in a benchmark is a user counter.
bool is_library_key(const std::string& key) {
  static const std::string kKeys =
      " name run_name run_type aggregate_name aggregate_unit family_index "
      "per_family_instance_index repetitions repetition_index threads iterations real_time "
      "cpu_time time_unit items_per_second bytes_per_second label error_occurred error_message "
      "skipped skip_message ";
  return kKeys.find(" " + key + " ") != std::string::npos;
}

double seconds_per(const std::string& unit) {
  return unit == "ns" ? 1e-9 : unit == "us" ? 1e-6 : unit == "ms" ? 1e-3 : 1.0;
}

// The benchmarks of one name in a file, before one result is chosen.
struct NameSamples {
  std::string name;
  const json* median = nullptr;
  const json* mean = nullptr;
  std::vector<const json*> iterations;
  int repetitions = 0;
};

BenchEntry entry_from(const json& b, const std::string& name, std::string statistic) {
  BenchEntry e;
  e.name = name;
  const BenchNameParts parts = split_benchmark_name(name);
  e.family = parts.family;
  e.variant = parts.variant;
  e.size = parts.size;
  e.real_time = number_at(b, "real_time").value_or(0);
  e.time_unit = text_at(b, "time_unit");
  if (e.time_unit.empty()) e.time_unit = "ns";
  e.items_per_second = number_at(b, "items_per_second");
  e.bytes_per_second = number_at(b, "bytes_per_second");
  for (const auto& [key, value] : b.items()) {
    if (!is_library_key(key) && value.is_number() && std::isfinite(value.get<double>()))
      e.counters[key] = value.get<double>();
  }
  e.statistic = std::move(statistic);
  return e;
}

// The mean of each figure over the iterations that have it.
BenchEntry mean_of(const std::vector<const json*>& runs, const std::string& name) {
  BenchEntry e = entry_from(
      *runs.front(), name, runs.size() == 1 ? "one run" : "mean of " + std::to_string(runs.size()));
  if (runs.size() == 1) return e;
  auto mean = [&](const char* key) -> std::optional<double> {
    double sum = 0;
    std::size_t n = 0;
    for (const json* b : runs) {
      if (const auto v = number_at(*b, key)) sum += *v, ++n;
    }
    return n == 0 ? std::nullopt : std::optional<double>(sum / double(n));
  };
  e.real_time = mean("real_time").value_or(0);
  e.items_per_second = mean("items_per_second");
  e.bytes_per_second = mean("bytes_per_second");
  for (auto& [key, value] : e.counters) value = mean(key.c_str()).value_or(value);
  return e;
}

Status check_benchmark(const json& b, const std::string& file) {
  if (!b.is_object() || text_at(b, "name").empty())
    return make_error(file + ": a benchmark without a name");
  const std::string name = text_at(b, "name");
  if (flag_at(b, "error_occurred") || flag_at(b, "skipped")) return ok_status();
  if (!number_at(b, "real_time"))
    return make_error(file + ": benchmark " + name + " has no real_time");
  const std::string unit = text_at(b, "time_unit");
  if (!unit.empty() && unit != "ns" && unit != "us" && unit != "ms" && unit != "s")
    return make_error(file + ": benchmark " + name + " has an unknown time_unit '" + unit + "'");
  return ok_status();
}

// The name a benchmark's samples share: run_name when the file has it (Google Benchmark 1.5 on),
// else the name less an aggregate's suffix.
std::string base_name(const json& b) {
  std::string base = text_at(b, "run_name");
  if (base.empty()) {
    base = text_at(b, "name");
    const std::string aggregate = text_at(b, "aggregate_name");
    if (!aggregate.empty() && base.ends_with("_" + aggregate))
      base.resize(base.size() - aggregate.size() - 1);
  }
  return strip_benchmark_modifiers(base);
}

// Google Benchmark writes a non-finite number (a counter's cv when its mean is 0) as NaN,
// Infinity or -Infinity, which JSON lacks; outside strings they become null, read as no figure.
std::string null_for_non_finite(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (in_string || ch == '"') {
      out += ch;
      if (in_string && ch == '\\' && i + 1 < text.size())
        out += text[++i];
      else
        in_string = in_string ? ch != '"' : true;
      continue;
    }
    std::size_t word = 0;
    for (const std::string_view w : {"-Infinity", "Infinity", "-NaN", "NaN"})
      if (word == 0 && text.substr(i).starts_with(w)) word = w.size();
    out += word ? "null" : std::string(1, ch);
    if (word) i += word - 1;
  }
  return out;
}

}  // namespace

std::string strip_benchmark_modifiers(const std::string& name) {
  static const char* const kFlags[] = {"real_time", "manual_time", "process_time"};
  static const char* const kKeys[] = {"iterations:", "repeats:", "min_time:", "min_warmup_time:"};
  std::string out;
  for (const std::string& part : split(name, '/')) {
    bool modifier = false;
    for (const char* f : kFlags) modifier = modifier || part == f;
    for (const char* k : kKeys) modifier = modifier || part.starts_with(k);
    if (modifier) continue;
    out += (out.empty() ? "" : "/") + part;
  }
  return out;
}

BenchNameParts split_benchmark_name(const std::string& name) {
  std::vector<std::string> parts, threads;
  for (std::string& part : split(name, '/'))
    (part.starts_with("threads:") ? threads : parts).push_back(std::move(part));
  if (parts.empty()) parts.emplace_back();
  BenchNameParts p;
  p.family = parts.front();
  if (parts.size() >= 3) {
    p.size = parts.back();
    for (std::size_t i = 1; i + 1 < parts.size(); ++i) p.variant += (i > 1 ? "/" : "") + parts[i];
  } else if (parts.size() == 2) {
    p.variant = parts[1];
  }
  for (const std::string& t : threads) p.variant += (p.variant.empty() ? "" : " ") + t;
  return p;
}

Result<BenchRun> parse_benchmark_json(std::string_view text, const std::string& file) {
  json doc;
  try {
    doc = json::parse(null_for_non_finite(text));
  } catch (const json::parse_error& e) {
    return make_error(file + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("benchmarks") || !doc["benchmarks"].is_array())
    return make_error(file +
                      ": not Google Benchmark JSON output (no \"benchmarks\" array; write it "
                      "with --benchmark_out=FILE --benchmark_out_format=json)");
  BenchRun run;
  run.file = file;
  if (const auto c = doc.find("context"); c != doc.end() && c->is_object()) {
    for (const auto& [key, value] : c->items())
      if (value.is_primitive() && !value.is_null())
        run.context[key] = value.is_string() ? value.get<std::string>() : value.dump();
  }
  std::vector<NameSamples> samples;
  std::set<std::string> failed;
  for (const json& b : doc["benchmarks"]) {
    STEPMAP_TRY(check_benchmark(b, file));
    const std::string name = base_name(b);
    if (flag_at(b, "error_occurred") || flag_at(b, "skipped")) {
      std::string message = text_at(b, "error_message");
      if (message.empty()) message = text_at(b, "skip_message");
      if (failed.insert(name).second) run.failures.push_back({name, message});
      continue;
    }
    auto it = std::find_if(samples.begin(), samples.end(),
                           [&](const NameSamples& s) { return s.name == name; });
    if (it == samples.end()) {
      it = samples.emplace(samples.end());
      it->name = name;
    }
    const std::string run_type = text_at(b, "run_type");
    const std::string aggregate = text_at(b, "aggregate_name");
    it->repetitions = std::max(it->repetitions, int(number_at(b, "repetitions").value_or(0)));
    run.has_aggregates = run.has_aggregates || run_type == "aggregate";
    if (run_type == "aggregate" && aggregate == "median")
      it->median = &b;
    else if (run_type == "aggregate" && aggregate == "mean")
      it->mean = &b;
    else if (run_type != "aggregate")
      it->iterations.push_back(&b);
  }
  for (const NameSamples& s : samples) {
    if (s.median) {
      run.entries.push_back(
          entry_from(*s.median, s.name,
                     s.repetitions > 0 ? "median of " + std::to_string(s.repetitions) : "median"));
    } else if (!s.iterations.empty()) {
      run.entries.push_back(mean_of(s.iterations, s.name));
    } else if (s.mean) {
      run.entries.push_back(entry_from(*s.mean, s.name, "mean"));
    }
  }
  return run;
}

std::string context_label(const BenchRun& run) {
  auto get = [&](const char* key) {
    const auto it = run.context.find(key);
    return it == run.context.end() ? std::string() : it->second;
  };
  if (const std::string device = get("device"); !device.empty() && device != "none") {
    const std::string threads = get("lp_num_threads");
    return threads.empty() ? device : device + ", LP_NUM_THREADS=" + threads;
  }
  for (const char* key : {"cpu", "host_name"})
    if (const std::string label = get(key); !label.empty()) return label;
  return fs::path(run.file).filename().string();
}

void label_runs(std::vector<BenchRun>& runs, const std::vector<std::string>& labels) {
  for (std::size_t i = 0; i < runs.size(); ++i)
    runs[i].label = i < labels.size() && !labels[i].empty() ? labels[i] : context_label(runs[i]);
  auto shared = [&](std::size_t i) {
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (j != i && runs[j].label == runs[i].label) return true;
    return false;
  };
  std::vector<bool> clash(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) clash[i] = shared(i);
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (clash[i]) runs[i].label += " (" + fs::path(runs[i].file).filename().string() + ")";
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (shared(i)) runs[i].label += " #" + std::to_string(i + 1);
}

Throughput entry_throughput(const BenchEntry& e) {
  if (e.items_per_second) return {*e.items_per_second, "items/s"};
  if (e.bytes_per_second) return {*e.bytes_per_second, "bytes/s"};
  const double seconds = e.real_time * seconds_per(e.time_unit);
  return {seconds > 0 ? 1.0 / seconds : 0.0, "runs/s"};
}

std::optional<double> speedup(const BenchEntry& a, const BenchEntry& b) {
  const Throughput ta = entry_throughput(a), tb = entry_throughput(b);
  if (ta.unit == tb.unit)
    return ta.value > 0 && tb.value > 0 ? std::optional(ta.value / tb.value) : std::nullopt;
  const double sa = a.real_time * seconds_per(a.time_unit);
  const double sb = b.real_time * seconds_per(b.time_unit);
  if (!(sa > 0 && sb > 0)) return std::nullopt;
  return sb / sa;
}

namespace {

const BenchEntry* find_entry(const BenchRun& run, const std::string& family,
                             const std::string& variant, const std::string& size) {
  for (const BenchEntry& e : run.entries)
    if (e.family == family && e.variant == variant && e.size == size) return &e;
  return nullptr;
}

std::optional<double> fraction(const BenchEntry& e, const char* counter) {
  const auto it = e.counters.find(counter);
  return it == e.counters.end() ? std::nullopt : std::optional<double>(it->second);
}

BenchCell cell_for(const BenchRun& run, const BenchEntry& e) {
  BenchCell c;
  c.present = true;
  c.throughput = entry_throughput(e);
  c.copy_fraction = fraction(e, "copy_fraction");
  c.fma_fraction = fraction(e, "fma_fraction");
  if (const BenchEntry* ref = find_entry(run, e.family, "reference", e.size))
    c.vs_reference = speedup(e, *ref);
  if (const BenchEntry* cv = find_entry(run, e.family, "opencv", e.size))
    c.vs_opencv = speedup(e, *cv);
  return c;
}

// A row of a family's table.
struct RowKey {
  std::string size, variant;
  bool operator==(const RowKey&) const = default;
};

}  // namespace

std::vector<BenchTable> build_bench_tables(const std::vector<BenchRun>& runs) {
  std::vector<std::string> families;
  for (const BenchRun& run : runs)
    for (const BenchEntry& e : run.entries) add_unique(families, e.family);
  std::vector<BenchTable> tables;
  for (const std::string& family : families) {
    std::vector<std::string> sizes;
    std::vector<RowKey> keys;
    for (const BenchRun& run : runs)
      for (const BenchEntry& e : run.entries)
        if (e.family == family) add_unique(sizes, e.size);
    for (const std::string& size : sizes)
      for (const BenchRun& run : runs)
        for (const BenchEntry& e : run.entries)
          if (e.family == family && e.size == size) add_unique(keys, RowKey{size, e.variant});
    BenchTable table;
    table.family = family;
    for (const RowKey& key : keys) {
      BenchRow row{key.size, key.variant, "", {}};
      for (const BenchRun& run : runs) {
        const BenchEntry* e = find_entry(run, family, key.variant, key.size);
        row.cells.push_back(e ? cell_for(run, *e) : BenchCell{});
        const BenchCell& c = row.cells.back();
        if (c.present && row.unit.empty()) row.unit = c.throughput.unit;
        table.has_copy_fraction = table.has_copy_fraction || c.copy_fraction.has_value();
        table.has_fma_fraction = table.has_fma_fraction || c.fma_fraction.has_value();
        table.has_reference = table.has_reference || c.vs_reference.has_value();
        table.has_opencv = table.has_opencv || c.vs_opencv.has_value();
      }
      table.rows.push_back(std::move(row));
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

std::string chart_file_name(const std::string& family) {
  std::string name = family.empty() ? "unnamed" : family;
  for (char& ch : name) {
    const bool plain =
        std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.';
    if (!plain) ch = '_';
  }
  if (name.front() == '.') name.front() = '_';
  return name + ".png";
}

json chart_series(const BenchTable& table, const std::vector<BenchRun>& runs) {
  std::vector<std::string> units;
  for (const BenchRow& row : table.rows) add_unique(units, row.unit);
  std::string unit_text;
  for (const std::string& u : units) unit_text += (unit_text.empty() ? "" : ", ") + u;
  json groups = json::array();
  for (const BenchRow& row : table.rows) {
    std::string g = row.variant.empty() ? table.family : row.variant;
    if (!row.size.empty()) g += "\n" + row.size;
    if (units.size() > 1) g += "\n(" + row.unit + ")";
    groups.push_back(g);
  }
  json series = json::array();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    json values = json::array();
    for (const BenchRow& row : table.rows) {
      const BenchCell& c = row.cells[r];
      values.push_back(c.present && c.throughput.value > 0 ? json(c.throughput.value) : json());
    }
    series.push_back({{"label", runs[r].label}, {"values", values}});
  }
  return {{"title", table.family + ": throughput per variant and size"},
          {"xlabel", "variant and size"},
          {"ylabel", "throughput (" + unit_text + ", log scale)"},
          {"groups", groups},
          {"runs", series}};
}

std::string strip_ansi(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\x1b') {
      out += text[i];
      continue;
    }
    if (i + 1 < text.size() && text[i + 1] == '[') {
      // CSI: parameters and intermediates up to a final byte in @..~.
      i += 2;
      while (i < text.size() && !(text[i] >= '@' && text[i] <= '~')) ++i;
    } else if (i + 1 < text.size()) {
      ++i;  // a two-byte escape
    }
  }
  return out;
}

}  // namespace stepmap::apps
