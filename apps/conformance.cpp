#include "stepmap/apps/conformance.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/share_files.h"
#include "stepmap/conformance/case_file.h"
#include "stepmap/conformance/suite.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/context.h"

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;
using conformance::CaseResult;
using conformance::KernelSummary;

constexpr int kJsonSchema = 1;
constexpr std::uint64_t kMaxSpirvBytes = std::uint64_t{64} << 20;

// The pipeline names a --spirv may replace: every entry's shader, and the native-float variants
// built from the same sources.
bool known_pipeline(const std::string& name) {
  if (conformance::find_kernel(name)) return true;
  return name == "depth_points_native_float" || name == "scatter_max_heights_native_float";
}

Result<std::map<std::string, std::vector<std::uint32_t>>> read_spirv_overrides(
    const std::vector<std::string>& specs) {
  std::map<std::string, std::vector<std::uint32_t>> out;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      return make_error("--spirv " + spec + ": expected NAME=FILE");
    const std::string name = spec.substr(0, eq), path = spec.substr(eq + 1);
    if (!known_pipeline(name))
      return make_error("--spirv " + spec + ": no shader '" + name + "' (see --list)");
    auto bytes = read_file_bounded(path, kMaxSpirvBytes);
    if (!bytes) return bytes.error();
    if (bytes->size() < 20 || bytes->size() % 4 != 0)
      return make_error(path + ": not SPIR-V (not a whole number of 32-bit words)");
    std::vector<std::uint32_t> words(bytes->size() / 4);
    std::memcpy(words.data(), bytes->data(), bytes->size());
    if (words[0] != 0x07230203u) return make_error(path + ": not SPIR-V (no magic number)");
    out[name] = std::move(words);
  }
  return out;
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void print_header(const vk::Context& ctx, const ConformanceOptions& o) {
  const auto& d = ctx.snapshot();
  const std::string what =
      o.replay.empty() ? "seed " + std::to_string(o.seed) + ", " + std::to_string(o.cases) +
                             " generated cases a kernel" + (o.recorded ? " and the recorded" : "")
                       : "replaying " + o.replay;
  std::printf("stepmap conformance on %s (%s, %s), Vulkan %s; %s%s\n", d.name.c_str(),
              std::string(vk::to_string(d.type)).c_str(), d.driver_name.c_str(),
              vk::api_version_string(d.api_version).c_str(), what.c_str(),
              ctx.validation_enabled() ? ", validation on" : "");
}

void print_columns() {
  std::printf("%-20s %5s %6s  %-17s %-18s  %s\n", "kernel", "cases", "failed", "worst/limit",
              "worst case seed", "worst measure");
}

void print_line(const KernelSummary& s) {
  const CaseResult& w = s.worst;
  const conformance::Measure* m = w.worst();
  const std::string figure = !w.error.empty() ? "error"
                             : m              ? number(m->value) + " / " + number(m->limit)
                                              : "-";
  const std::string what = !w.error.empty() ? w.error : m ? m->name : "";
  std::printf("%-20s %5u %6u  %-17s %-18s  %s  %s\n", s.kernel.c_str(), s.cases, s.failed,
              figure.c_str(), hex(w.seed).c_str(), what.c_str(), s.pass() ? "pass" : "FAIL");
}

nlohmann::json case_json(const CaseResult& r) {
  nlohmann::json j;
  j["seed"] = r.seed;
  j["description"] = r.description;
  j["pass"] = r.pass();
  if (!r.error.empty()) j["error"] = r.error;
  j["measures"] = nlohmann::json::array();
  for (const auto& m : r.measures)
    j["measures"].push_back(
        {{"name", m.name}, {"value", m.value}, {"limit", m.limit}, {"pass", m.pass()}});
  return j;
}

nlohmann::json report_json(const vk::Context& ctx, const ConformanceOptions& o,
                           const std::string& recorded_folder,
                           const std::vector<KernelSummary>& summaries, bool validation_clean,
                           bool pass) {
  const auto& d = ctx.snapshot();
  nlohmann::json j;
  j["schema"] = kJsonSchema;
  j["device"] = {{"name", d.name},
                 {"type", std::string(vk::to_string(d.type))},
                 {"driver", d.driver_name},
                 {"driver_info", d.driver_info},
                 {"driver_version", d.driver_version},
                 {"vulkan_api", vk::api_version_string(d.api_version)},
                 {"subgroup_size", d.subgroup_size},
                 {"float32_atomic_min_max", d.float32_atomic_min_max},
                 {"storage_buffer_8bit", d.storage_buffer_8bit}};
  j["seed"] = o.seed;
  j["cases_per_kernel"] = o.cases;
  j["recorded_cases_folder"] = recorded_folder;
  j["validation"] = {{"on", ctx.validation_enabled()},
                     {"errors", ctx.validation_errors()},
                     {"warnings", ctx.validation_warnings()},
                     {"clean", validation_clean}};
  j["replaced_spirv"] = nlohmann::json::array();
  for (const std::string& s : o.spirv) j["replaced_spirv"].push_back(s);
  j["kernels"] = nlohmann::json::array();
  for (const KernelSummary& s : summaries) {
    const auto* entry = conformance::find_kernel(s.kernel);
    j["kernels"].push_back({{"name", s.kernel},
                            {"shader", "shaders/" + s.kernel + ".comp"},
                            {"tolerance", entry ? std::string(entry->tolerance) : ""},
                            {"cases", s.cases},
                            {"recorded_cases", s.recorded},
                            {"failed", s.failed},
                            {"features", s.features},
                            {"worst", case_json(s.worst)},
                            {"pass", s.pass()}});
  }
  j["pass"] = pass;
  return j;
}

// Checks what was asked before any work starts: kernels, output folder, replay file.
Status check_usage(const ConformanceOptions& o) {
  for (const std::string& k : o.kernels)
    if (!conformance::find_kernel(k))
      return make_error("--kernel " + k + ": no such kernel (see --list)");
  if (!o.replay.empty()) {
    if (Status s = check_regular_file(o.replay); !s.ok())
      return make_error("--replay " + s.message());
  }
  if (!o.keep_failures.empty()) {
    std::error_code ec;
    fs::create_directories(o.keep_failures, ec);
    if (ec || !fs::is_directory(o.keep_failures))
      return make_error("--keep-failures " + o.keep_failures + ": cannot create the folder");
  }
  return Status{};
}

// The recorded cases: every *.case of the folder, read whole (a damaged one is an error, since
// it is stepmap's own data), in name order.
struct Recorded {
  std::string folder;                                                // empty when not asked for
  std::vector<std::pair<std::string, conformance::CaseFile>> cases;  // name, file
};

Result<Recorded> read_recorded(const ConformanceOptions& o) {
  Recorded out;
  if (!o.recorded) return out;
  fs::path dir = o.recorded_dir;
  if (dir.empty()) {
    auto found = find_shared("conformance", "conformance/cases");
    if (!found)
      return make_error("the recorded cases: " + found.message() + " (or run with --no-recorded)");
    dir = *found;
  }
  std::error_code ec;
  std::vector<fs::path> paths;
  for (const auto& f : fs::directory_iterator(dir, ec))
    if (f.path().extension() == ".case") paths.push_back(f.path());
  if (ec) return make_error(dir.string() + ": " + ec.message());
  std::sort(paths.begin(), paths.end());
  out.folder = dir.string();
  for (const fs::path& p : paths) {
    auto file = conformance::read_case_file(p.string());
    if (!file) return file.error();
    out.cases.emplace_back(p.stem().string(), std::move(*file));
  }
  return out;
}

// Whether the validation layer (when on) said nothing; what it said goes to standard error.
bool report_validation(const vk::Context& ctx) {
  if (!ctx.validation_enabled() || (ctx.validation_errors() == 0 && ctx.validation_warnings() == 0))
    return true;
  spdlog::error("the validation layer reported {} error(s) and {} warning(s):",
                ctx.validation_errors(), ctx.validation_warnings());
  for (const auto& m : ctx.validation_messages()) spdlog::error("  {}", m);
  return false;
}

// Whether --spirv replaces pipeline `name` but not its native-float variant.
bool replaces_only_portable(const ConformanceOptions& o, const std::string& name) {
  bool portable = false, native = false;
  for (const std::string& spec : o.spirv) {
    const std::string replaced = spec.substr(0, spec.find('='));
    portable = portable || replaced == name;
    native = native || replaced == name + "_native_float";
  }
  return portable && !native;
}

// Replaced portable scatter pipelines: then no case may take a built-in native-float variant.
bool portable_only(const ConformanceOptions& o) {
  return replaces_only_portable(o, "depth_points") ||
         replaces_only_portable(o, "scatter_max_heights");
}

int list_kernels() {
  for (const auto& e : conformance::kernel_entries()) {
    std::printf("%-20s shaders/%s.comp\n  cases: %s\n  tolerance: %s\n",
                std::string(e.name).c_str(), std::string(e.name).c_str(),
                std::string(e.summary).c_str(), std::string(e.tolerance).c_str());
  }
  return kExitOk;
}

// Whether the kernel's output now equals the output kept in the file (the blobs "actual.*");
// nullopt when the file keeps none (a case written by hand, or inputs only).
std::optional<bool> same_actual(const conformance::CaseFile& kept,
                                const conformance::CaseFile& now) {
  std::optional<bool> same;
  for (const auto& [name, bytes] : kept.blobs) {
    if (name.rfind("actual.", 0) != 0) continue;
    const auto it = now.blobs.find(name);
    same = same.value_or(true) && it != now.blobs.end() && it->second == bytes;
  }
  return same;
}

int replay_case(vk::Context& ctx, const ConformanceOptions& o) {
  auto file = conformance::read_case_file(o.replay);
  if (!file) {
    spdlog::error("{}", file.message());
    return kExitUsage;
  }
  const auto* entry = conformance::find_kernel(file->kernel);
  if (!entry) {
    spdlog::error("{}: no kernel '{}' in this build (see --list)", o.replay, file->kernel);
    return kExitUsage;
  }
  conformance::RunOptions run;
  run.keep = true;
  run.portable_only = portable_only(o);
  const CaseResult r = entry->replay(ctx, *file, run);
  KernelSummary s;
  s.kernel = r.kernel;
  s.cases = 1;
  s.failed = r.pass() ? 0 : 1;
  s.worst = r;
  print_columns();
  print_line(s);
  for (const auto& m : r.measures)
    std::printf("  %-64s %10s <= %-8s %s\n", m.name.c_str(), number(m.value).c_str(),
                number(m.limit).c_str(), m.pass() ? "ok" : "FAIL");
  if (const auto same = r.file ? same_actual(*file, *r.file) : std::nullopt) {
    std::printf("  the kernel's output %s the one kept in the file\n",
                *same ? "equals" : "differs from");
  }
  if (const auto kept = file->numbers.find("measured"); kept != file->numbers.end()) {
    std::vector<double> now;
    for (const auto& m : r.measures) now.push_back(m.value);
    std::printf("  the figures %s those kept in the file\n",
                now == kept->second ? "equal" : "differ from");
  }
  const bool clean = report_validation(ctx);
  return r.pass() && clean ? kExitOk : kExitNotMet;
}

Status keep_failures(const std::string& folder, const std::vector<KernelSummary>& summaries) {
  for (const KernelSummary& s : summaries) {
    for (const CaseResult& r : s.failures) {
      if (!r.file) continue;
      conformance::CaseFile file = *r.file;
      std::vector<double> measured;
      for (const auto& m : r.measures) measured.push_back(m.value);
      file.numbers["measured"] = measured;  // what this run found, for the replay to compare
      const std::string path =
          (fs::path(folder) / (r.kernel + "-" + hex(r.seed) + ".case")).string();
      if (Status w = conformance::write_case_file(path, file); !w.ok()) return w;
      spdlog::info("kept {} (replay: stepmap conformance --replay {})", path, path);
    }
  }
  return Status{};
}

}  // namespace

int run_conformance(const ConformanceOptions& o) {
  if (o.list) return list_kernels();
  if (Status s = check_usage(o); !s.ok()) {
    spdlog::error("{}", s.message());
    return kExitUsage;
  }
  auto overrides = read_spirv_overrides(o.spirv);
  if (!overrides) {
    spdlog::error("{}", overrides.message());
    return kExitUsage;
  }
  vk::ContextOptions co;
  co.validation = o.validate ? vk::Validation::Required : vk::Validation::Off;
  co.device_selector = o.device;
  co.spirv_overrides = std::move(*overrides);
  auto ctx = vk::Context::create(co);
  if (!ctx) {
    spdlog::error("{}", ctx.message());
    return kExitEnvironment;
  }
  print_header(*ctx, o);
  if (!o.replay.empty()) return replay_case(*ctx, o);
  auto recorded = read_recorded(o);
  if (!recorded) {
    spdlog::error("{}", recorded.message());
    return kExitEnvironment;
  }
  print_columns();

  conformance::RunOptions run;
  run.keep = !o.keep_failures.empty();
  run.portable_only = portable_only(o);
  std::vector<KernelSummary> summaries;
  bool all_pass = true;
  for (const auto& e : conformance::kernel_entries()) {
    if (!o.kernels.empty() &&
        std::find(o.kernels.begin(), o.kernels.end(), std::string(e.name)) == o.kernels.end())
      continue;
    summaries.push_back(conformance::run_cases(*ctx, e, o.cases, o.seed, run));
    for (const auto& [name, file] : recorded->cases) {
      if (file.kernel != e.name) continue;
      CaseResult r = e.replay(*ctx, file, run);
      r.origin = name;
      r.description = "recorded " + name + ": " + r.description;
      conformance::add_case(summaries.back(), std::move(r));
      ++summaries.back().recorded;
    }
    print_line(summaries.back());
    std::fflush(stdout);
    all_pass = all_pass && summaries.back().pass();
  }
  const bool validation_clean = !ctx->validation_enabled() ||
                                (ctx->validation_errors() == 0 && ctx->validation_warnings() == 0);
  if (!validation_clean) {
    spdlog::error("the validation layer reported {} error(s) and {} warning(s):",
                  ctx->validation_errors(), ctx->validation_warnings());
    for (const auto& m : ctx->validation_messages()) spdlog::error("  {}", m);
  }
  const bool pass = all_pass && validation_clean;
  if (!o.keep_failures.empty()) {
    if (Status s = keep_failures(o.keep_failures, summaries); !s.ok()) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
  }
  if (!o.json.empty()) {
    const auto j = report_json(*ctx, o, recorded->folder, summaries, validation_clean, pass);
    if (Status s = write_text_atomically(o.json, j.dump(2) + "\n"); !s.ok()) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
  }
  std::printf("%s\n", pass ? "all kernels conform" : "conformance FAILED");
  return pass ? kExitOk : kExitNotMet;
}

}  // namespace stepmap::apps
